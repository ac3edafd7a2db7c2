#include "daemon/store_files.h"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace gyrocomp::server::daemon {

namespace {

namespace fs = std::filesystem;

void MakePrivate(const fs::path& path, fs::perms perms) {
  std::error_code error;
  fs::permissions(path, perms, fs::perm_options::replace, error);
  if (error)
    spdlog::warn("cannot restrict {} to mode {:o}: {}", path.string(), static_cast<unsigned>(perms),
                 error.message());
}

}  // namespace

StoreLock::StoreLock(const std::string& database_path) {
  const fs::path folder = fs::path(database_path).parent_path();
  std::error_code error;
  if (!folder.empty()) fs::create_directories(folder, error);
  const std::string path = database_path + ".lock";
  used_before_ = fs::exists(path, error);
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (fd_ < 0) {
    throw std::runtime_error("cannot open the store's lock file " + path + ": " +
                             std::strerror(errno));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int why = errno;
    ::close(fd_);
    fd_ = -1;
    if (why == EWOULDBLOCK) {
      throw std::runtime_error("the store " + database_path +
                               " is in use by another gyrocompd (it holds " + path +
                               "); stop that one, or give this one another --data-dir");
    }
    throw std::runtime_error("cannot lock " + path + ": " + std::strerror(why));
  }
}

StoreLock::~StoreLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

void PrepareStoreFiles(const std::string& database_path, bool used_before) {
  const fs::path file(database_path);
  const fs::path folder = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  fs::create_directories(folder);
  MakePrivate(folder, fs::perms::owner_all);
  std::error_code error;
  const bool exists = fs::exists(file, error);
  if (!exists) {
    if (used_before) {
      spdlog::warn(
          "the store {} is missing although a gyrocompd has used {} before: starting "
          "with no jobs. If it was deleted by mistake, stop gyrocompd and restore it "
          "from a backup (docs/daemon.md, Backups)",
          database_path, folder.string());
    } else {
      spdlog::info("no store at {}: creating a new, empty one", database_path);
    }
    // Created here with mode 0600, so SQLite's -wal and -shm get it too.
    const int fd = ::open(database_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    if (fd >= 0) ::close(fd);
  } else if (fs::file_size(file, error) == 0 && !error) {
    spdlog::warn(
        "the store {} is empty (0 bytes): starting with no jobs. If it held jobs, it "
        "was truncated; stop gyrocompd and restore it from a backup (docs/daemon.md, "
        "Backups)",
        database_path);
  }
  const fs::perms owner_rw = fs::perms::owner_read | fs::perms::owner_write;
  for (const char* suffix : {"", "-wal", "-shm"}) {
    const fs::path path = database_path + suffix;
    if (fs::exists(path, error)) MakePrivate(path, owner_rw);
  }
}

}  // namespace gyrocomp::server::daemon
