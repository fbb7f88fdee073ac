#include "render/video.h"

#include <fmt/format.h>
#include <sys/wait.h>

#include <filesystem>

namespace qocsim::render {

core::Result<VideoWriter> VideoWriter::Open(const std::string& path, int width, int height,
                                            int fps) {
  if (fps < 1 || fps > 240)
    return core::BadInput(fmt::format("must be 1..240, got {}", fps), "fps");
  if (width % 2 || height % 2)
    return core::BadInput("width and height must be even for H.264", "size");
  VideoWriter w;
  w.path_ = path;
  w.tmp_ = path + ".tmp.mp4";
  w.width_ = width;
  w.height_ = height;
  const std::string cmd = fmt::format(
      "ffmpeg -loglevel error -y -f rawvideo -pix_fmt rgba -s {}x{} -r {} -i - -c:v libx264 "
      "-preset veryfast -pix_fmt yuv420p -movflags +faststart '{}'",
      width, height, fps, w.tmp_);
  w.pipe_ = popen(cmd.c_str(), "w");
  if (!w.pipe_) return core::RuntimeFailure("cannot start ffmpeg (is it installed?)", path);
  return w;
}

VideoWriter::VideoWriter(VideoWriter&& o) noexcept
    : pipe_(o.pipe_),
      path_(std::move(o.path_)),
      tmp_(std::move(o.tmp_)),
      width_(o.width_),
      height_(o.height_),
      frames_(o.frames_) {
  o.pipe_ = nullptr;
}

VideoWriter::~VideoWriter() {
  if (pipe_) {
    pclose(pipe_);
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

core::Status VideoWriter::Add(const Image& f) {
  if (f.width != width_ || f.height != height_)
    return core::RuntimeFailure("frame size changed", path_);
  if (std::fwrite(f.rgba.data(), 1, f.rgba.size(), pipe_) != f.rgba.size()) {
    return core::RuntimeFailure("ffmpeg stopped taking frames", path_);
  }
  ++frames_;
  return core::Ok{};
}

core::Status VideoWriter::Close() {
  const int status = pclose(pipe_);
  pipe_ = nullptr;
  std::error_code ec;
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::filesystem::remove(tmp_, ec);
    return core::RuntimeFailure("ffmpeg failed to encode the video", path_);
  }
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) return core::RuntimeFailure("cannot rename the video into place", path_);
  return core::Ok{};
}

}  // namespace qocsim::render
