#include "tubewalk/core/output_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "tubewalk/core/error.hpp"

namespace tubewalk::core {
namespace fs = std::filesystem;

namespace {

std::string errnoText(int e) { return std::error_code(e, std::generic_category()).message(); }

}  // namespace

OutputDirectory::OutputDirectory(const std::string& target, const std::string& field) : target_(target), field_(field) {
  while (target_.size() > 1 && target_.back() == '/') target_.pop_back();
  if (target.empty()) throw InputError(field, "\"\"", "must name a directory");
  std::error_code ec;
  const fs::path abs = fs::absolute(fs::path(target), ec).lexically_normal();
  fs::path t = abs;
  if (!t.has_filename()) t = t.parent_path();  // "dir/" -> "dir"
  const fs::path cwd = fs::current_path(ec);
  if (t == t.root_path() || (!ec && t == cwd.lexically_normal()))
    throw InputError(field, target, "must name a directory other than the current one or / (it is replaced as a whole)");
  const fs::path parent = t.parent_path();
  const std::string name = t.filename().string();
  if (!fs::is_directory(parent, ec)) {
    fs::create_directories(parent, ec);
    if (ec || !fs::is_directory(parent))
      throw InputError(field, target, "its parent directory " + parent.string() + " cannot be created: " + ec.message());
  }
  if (fs::exists(t, ec) && !fs::is_directory(t, ec))
    throw InputError(field, target, "exists and is not a directory");

  // Lock beside the target; a lock file unlinked by its previous holder while we opened it is retried.
  lock_ = (parent / ("." + name + ".tubewalk-lock")).string();
  for (int attempt = 0; attempt < 8 && lock_fd_ < 0; ++attempt) {
    const int fd = ::open(lock_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw InputError(field, target, "cannot create the lock file " + lock_ + ": " + errnoText(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      ::close(fd);
      if (e == EWOULDBLOCK)
        throw InputError(field, target,
                         "is being written by another tubewalk process (lock " + lock_ +
                             "); wait for it to finish or choose another directory");
      throw InputError(field, target, "cannot lock " + lock_ + ": " + errnoText(e));
    }
    struct stat held {}, now {};
    if (::fstat(fd, &held) == 0 && ::stat(lock_.c_str(), &now) == 0 && held.st_ino == now.st_ino &&
        held.st_dev == now.st_dev) {
      lock_fd_ = fd;
    } else {
      ::close(fd);  // the holder removed it as we opened it: take the new one
    }
  }
  if (lock_fd_ < 0) throw InputError(field, target, "cannot take the lock " + lock_ + " (it keeps changing)");

  // Temporary directories of killed runs (we hold the lock: nobody else uses them).
  const std::string tmp_prefix = "." + name + ".tubewalk-tmp-";
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(tmp_prefix, 0) == 0) {
      std::error_code rec;
      fs::remove_all(e.path(), rec);
    }
  }
  temp_ = (parent / (tmp_prefix + std::to_string(::getpid()))).string();
  fs::remove_all(temp_, ec);
  try {
    if (fs::is_directory(t)) {
      // Seed with the target's files: caches (DIR/design.json) are read from here, files this
      // run does not write stay as they were.
      fs::copy(t, temp_, fs::copy_options::recursive | fs::copy_options::copy_symlinks);
    } else {
      fs::create_directory(temp_);
    }
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(temp_, ec);
    release();
    throw InputError(field, target, std::string("cannot prepare the temporary directory ") + temp_ + ": " + e.code().message());
  }
}

OutputDirectory::~OutputDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
  }
  release();
}

void OutputDirectory::release() noexcept {
  if (lock_fd_ >= 0) {
    ::unlink(lock_.c_str());
    ::close(lock_fd_);
    lock_fd_ = -1;
  }
}

void OutputDirectory::commit() {
  if (committed_) return;
  std::error_code ec;
  const bool exists = fs::is_directory(target_, ec);
  if (exists) {
    if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
      fs::remove_all(temp_, ec);  // now the previous contents
    } else {
      // A file system without RENAME_EXCHANGE: two renames (a crash between them leaves the
      // previous contents in .NAME.tubewalk-tmp-PID-old beside the target).
      const std::string old = temp_ + "-old";
      if (::rename(target_.c_str(), old.c_str()) != 0 || ::rename(temp_.c_str(), target_.c_str()) != 0)
        throw InputError(field_, target_, "cannot replace the directory: " + errnoText(errno) + " (new files in " + temp_ + ")");
      fs::remove_all(old, ec);
    }
  } else if (::rename(temp_.c_str(), target_.c_str()) != 0) {
    throw InputError(field_, target_, "cannot create the directory: " + errnoText(errno) + " (files in " + temp_ + ")");
  }
  committed_ = true;
  release();
}

}  // namespace tubewalk::core
