#include "engine/io/output_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

namespace mpstopo {
namespace {

std::string reason(int error) { return error != 0 ? std::string(" (") + std::strerror(error) + ")" : ""; }

}  // namespace

std::filesystem::path temporary_name(const std::filesystem::path& target) {
  // Hidden, and with the process id: two runs into one folder never share a temporary file.
  std::string name = ".";
  name += target.filename().string();
  name += ".writing-";
  name += std::to_string(long(::getpid()));
  return target.parent_path() / name;
}

OutputFile::OutputFile(std::filesystem::path target)
    : target_(std::move(target)), temporary_(temporary_name(target_)) {
  errno = 0;
  out_.open(temporary_, std::ios::binary | std::ios::trunc);
  if (!out_) throw EnvironmentError(target_.string() + ": cannot open for writing" + reason(errno));
}

OutputFile::~OutputFile() {
  if (committed_) return;
  out_.close();
  std::error_code ignored;
  std::filesystem::remove(temporary_, ignored);
}

void OutputFile::commit() {
  errno = 0;
  out_.flush();
  const int flush_error = errno;
  if (!out_) throw EnvironmentError(target_.string() + ": write failed" + reason(flush_error));
  errno = 0;
  out_.close();
  if (out_.fail()) throw EnvironmentError(target_.string() + ": write failed" + reason(errno));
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
