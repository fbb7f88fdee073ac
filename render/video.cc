#include "render/video.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <vector>

#include "core/atomic_file.h"
#include "core/cleanup.h"

namespace qocsim::render {

core::Result<VideoWriter> VideoWriter::Open(const std::string& path, int width, int height,
                                            int fps) {
  if (fps < 1 || fps > 240)
    return core::BadInput(fmt::format("must be 1..240, got {}", fps), core::AtKey("fps"));
  if (width % 2 || height % 2)
    return core::BadInput("width and height must be even for H.264", core::AtKey("size"));
  VideoWriter w;
  w.path_ = path;
  w.tmp_ = core::TemporarySibling(path).string();  // two runs onto one path never share it
  w.width_ = width;
  w.height_ = height;
  // ffmpeg from an argument vector, never a shell: the path is one argument whatever it holds
  // (quotes, semicolons), and "file:" keeps a name with a colon or a leading dash a plain file.
  const std::string size = fmt::format("{}x{}", width, height), rate = std::to_string(fps);
  const std::string out = "file:" + w.tmp_;
  std::vector<std::string> args{
      "ffmpeg",    "-nostdin",   "-loglevel", "error",   "-y",       "-f",       "rawvideo",
      "-pix_fmt",  "rgba",       "-s",        size,      "-r",       rate,       "-i",
      "pipe:0",    "-c:v",       "libx264",   "-preset", "veryfast", "-pix_fmt", "yuv420p",
      "-movflags", "+faststart", "-f",        "mp4",     out};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0)
    return core::RuntimeFailure("cannot open a pipe to ffmpeg", core::AtFile(path));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
  const int spawned = posix_spawnp(&w.pid_, "ffmpeg", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[0]);
  if (spawned != 0) {
    close(fds[1]);
    return core::RuntimeFailure("cannot start ffmpeg (is it installed?)", core::AtFile(path));
  }
  core::RegisterChild(w.pid_);
  core::RegisterTemporary(w.tmp_);  // an interrupt stops ffmpeg and removes its file
  w.pipe_ = fdopen(fds[1], "w");
  if (!w.pipe_) {
    close(fds[1]);
    waitpid(w.pid_, nullptr, 0);
    return core::RuntimeFailure("cannot write to ffmpeg", core::AtFile(path));
  }
  return w;
}

// Closes the pipe (ffmpeg sees the end of its input) and waits for ffmpeg: its exit status.
int VideoWriter::Finish() {
  std::fclose(pipe_);
  pipe_ = nullptr;
  int status = 0;
  pid_t got;
  while ((got = waitpid(pid_, &status, 0)) == -1 && errno == EINTR) {
  }
  core::ReleaseChild(pid_);
  return got == -1 ? -1 : status;
}

VideoWriter::VideoWriter(VideoWriter&& o) noexcept
    : pipe_(o.pipe_),
      pid_(o.pid_),
      path_(std::move(o.path_)),
      tmp_(std::move(o.tmp_)),
      width_(o.width_),
      height_(o.height_),
      frames_(o.frames_) {
  o.pipe_ = nullptr;
}

VideoWriter::~VideoWriter() {
  if (pipe_) {
    Finish();
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
    core::ReleaseTemporary(tmp_);
  }
}

core::Status VideoWriter::Add(const Image& f) {
  if (f.width != width_ || f.height != height_)
    return core::RuntimeFailure("frame size changed", core::AtFile(path_));
  if (std::fwrite(f.rgba.data(), 1, f.rgba.size(), pipe_) != f.rgba.size()) {
    return core::RuntimeFailure("ffmpeg stopped taking frames", core::AtFile(path_));
  }
  ++frames_;
  return core::Ok{};
}

core::Status VideoWriter::Close() {
  const int status = Finish();
  std::error_code ec;
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::filesystem::remove(tmp_, ec);
    return core::RuntimeFailure("ffmpeg failed to encode the video", core::AtFile(path_));
  }
  std::filesystem::rename(tmp_, path_, ec);
  core::ReleaseTemporary(tmp_);
  if (ec) return core::RuntimeFailure("cannot rename the video into place", core::AtFile(path_));
  return core::Ok{};
}

}  // namespace qocsim::render
