#pragma once
// MP4 (H.264) by piping raw RGBA frames to the ffmpeg program (libx264), started with an
// argument vector (no shell). The file appears under its name only when Close() succeeds.
#include <sys/types.h>

#include <cstdio>
#include <string>

#include "core/result.h"
#include "render/image.h"

namespace qocsim::render {

class VideoWriter {
 public:
  static core::Result<VideoWriter> Open(const std::string& path, int width, int height, int fps);
  VideoWriter(VideoWriter&& other) noexcept;
  VideoWriter& operator=(VideoWriter&&) = delete;
  ~VideoWriter();
  core::Status Add(const Image& frame);
  core::Status Close();
  int frames() const { return frames_; }

 private:
  VideoWriter() = default;
  int Finish();
  std::FILE* pipe_ = nullptr;
  pid_t pid_ = -1;
  std::string path_, tmp_;
  int width_ = 0, height_ = 0, frames_ = 0;
};

}  // namespace qocsim::render
