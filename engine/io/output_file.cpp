#include "engine/io/output_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

namespace mpstopo {

std::filesystem::path temporary_name(const std::filesystem::path& target) {
  // Hidden, and with the process id: two runs into one folder never share a temporary file.
  std::string name = ".";
  name += target.filename().string();
  name += ".writing-";
  name += std::to_string(long(::getpid()));
  return target.parent_path() / name;
}

OutputFile::Sink::Sink() : buffer_(std::size_t(1) << 16) {
  setp(buffer_.data(), buffer_.data() + buffer_.size());
}

bool OutputFile::Sink::drain() {
  const char* at = pbase();
  std::size_t left = std::size_t(pptr() - pbase());
  while (left > 0 && error == 0) {
    const ssize_t wrote = ::write(fd, at, left);
    if (wrote < 0) {
      if (errno == EINTR) continue;  // a signal (SIGINT, say) arrived mid-write: go on
      error = errno;
    } else {
      at += wrote;
      left -= std::size_t(wrote);
    }
  }
  setp(buffer_.data(), buffer_.data() + buffer_.size());
  return error == 0;
}

OutputFile::Sink::int_type OutputFile::Sink::overflow(int_type c) {
  if (!drain()) return traits_type::eof();
  if (!traits_type::eq_int_type(c, traits_type::eof())) {
    *pptr() = traits_type::to_char_type(c);
    pbump(1);
  }
  return traits_type::not_eof(c);
}

OutputFile::OutputFile(std::filesystem::path target)
    : target_(std::move(target)), temporary_(temporary_name(target_)), stream_(&sink_) {
  sink_.fd = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (sink_.fd < 0) fail("cannot open for writing", errno);
}

OutputFile::~OutputFile() {
  if (committed_) return;
  if (sink_.fd >= 0) ::close(sink_.fd);
  std::error_code ignored;
  std::filesystem::remove(temporary_, ignored);
}

void OutputFile::fail(const std::string& what, int error) const {
  throw EnvironmentError(target_.string() + ": " + what +
                         (error != 0 ? std::string(" (") + std::strerror(error) + ")" : std::string()));
}

void OutputFile::commit() {
  stream_.flush();
  if (!sink_.drain() || !stream_) fail("write failed", sink_.error);
  const int fd = sink_.fd;
  sink_.fd = -1;
  if (::close(fd) != 0) fail("write failed", errno);
  std::error_code ec;
  std::filesystem::rename(temporary_, target_, ec);
  if (ec) throw EnvironmentError(target_.string() + ": cannot replace the file (" + ec.message() + ")");
  committed_ = true;
}

void write_file(const std::filesystem::path& target, std::string_view bytes) {
  OutputFile file(target);
  file.stream().write(bytes.data(), std::streamsize(bytes.size()));
  file.commit();
}

}  // namespace mpstopo
