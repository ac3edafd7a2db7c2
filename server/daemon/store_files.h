// The store's folder and files, made ready before the store opens: one
// daemon per store (an flock), private permissions (the folder 0700, the
// files 0600: jobs and tokens of other users are nobody else's business),
// and a warning where the store is missing or empty although a daemon has
// used the folder before (deleted or truncated, not a first start).
#pragma once

#include <string>

namespace gyrocomp::server::daemon {

// An exclusive flock on "<database>.lock", held while this lives; the lock
// file stays behind (so a later start knows the folder was used). Throws
// std::runtime_error with a clear message if another process holds it.
class StoreLock {
 public:
  explicit StoreLock(const std::string& database_path);
  ~StoreLock();
  StoreLock(const StoreLock&) = delete;
  StoreLock& operator=(const StoreLock&) = delete;

  // Whether the lock file existed before: a daemon has used this folder.
  bool used_before() const { return used_before_; }

 private:
  int fd_ = -1;
  bool used_before_ = false;
};

// Creates the folder if missing and makes it 0700; creates the store file
// 0600 if missing (SQLite gives its -wal and -shm files the same mode) or
// makes an existing one 0600; logs a warning for a store that is missing or
// empty in a used folder. Throws std::runtime_error if the folder cannot be made.
void PrepareStoreFiles(const std::string& database_path, bool used_before);

}  // namespace gyrocomp::server::daemon
