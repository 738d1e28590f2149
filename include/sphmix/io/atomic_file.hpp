#pragma once
/// \file
/// AtomicFile: write a file so that readers only ever see a complete version of it.
///
/// Output files of a long simulation are read while it runs (ParaView reloading a .pvd, a
/// script plotting a CSV) and survive crashes and wall-time kills. Writing in place would expose
/// a truncated file in both cases. AtomicFile writes to `<path>.tmp.<pid>` next to the target
/// and, on commit(), flushes it to disk and renames it onto `<path>`: rename within one
/// directory is atomic on POSIX, so `<path>` is always either the old or the new content. If the
/// AtomicFile is destroyed without commit() (an exception, an early return), the temporary file
/// is removed and `<path>` is untouched.
///
/// POSIX only (open/write/fsync/rename). One writer per target path at a time: two AtomicFiles
/// for the same path in one process would share the temporary name.

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

namespace sphmix {

namespace detail {

/// runtime_error "sphmix: cannot <action> '<path>': <strerror(err)>".
inline std::runtime_error io_error(std::string_view action, const std::filesystem::path& path, int err) {
  std::string msg = "sphmix: cannot ";
  msg += action;
  msg += " '";
  msg += path.string();
  msg += "': ";
  msg += std::strerror(err);
  return std::runtime_error(msg);
}

/// Flushes directory `dir` so that a rename inside it survives a power loss. Best effort: some
/// file systems refuse fsync on directories, and by then the new content is already in place.
inline void fsync_directory(const std::filesystem::path& dir) noexcept {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  (void)::close(fd);
}

}  // namespace detail

/// A file written under a temporary name and renamed onto its final name by commit().
class AtomicFile {
 public:
  /// Bytes buffered before they are handed to the kernel: large enough that writers may call
  /// write() once per number without a system call each time.
  static constexpr std::size_t buffer_capacity = std::size_t(1) << 20;

  /// Opens `<path>.tmp.<pid>` for writing (truncating a stale one left by a crashed process with
  /// the same pid), creating the parent directories of `path` if needed.
  /// Throws std::runtime_error naming the path and the system error.
  explicit AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
    if (path_.empty() || !path_.has_filename()) {
      throw std::runtime_error("sphmix: AtomicFile needs a file name, got '" + path_.string() + "'");
    }
    const std::filesystem::path parent = path_.parent_path();
    if (!parent.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(parent, ec);
      if (ec) throw detail::io_error("create directory", parent, ec.value());
    }
    temp_ = path_;
    temp_ += ".tmp." + std::to_string(static_cast<long long>(::getpid()));
    // 0666 filtered by the umask, like any ordinary file the user creates.
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd_ < 0) throw detail::io_error("create", temp_, errno);
    buffer_.reserve(buffer_capacity);
  }

  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  AtomicFile& operator=(AtomicFile&&) = delete;

  /// Takes over the open temporary file; `other` is left with nothing to commit or clean up.
  AtomicFile(AtomicFile&& other) noexcept
      : path_(std::move(other.path_)),
        temp_(std::exchange(other.temp_, std::filesystem::path())),
        buffer_(std::move(other.buffer_)),
        fd_(std::exchange(other.fd_, -1)),
        committed_(std::exchange(other.committed_, false)) {}

  /// Without commit(): closes and removes the temporary file, leaving `path()` as it was.
  ~AtomicFile() {
    if (fd_ >= 0) (void)::close(fd_);
    if (!committed_ && !temp_.empty()) {
      std::error_code ec;  // nothing useful to do about a failure in a destructor
      std::filesystem::remove(temp_, ec);
    }
  }

  /// Appends bytes to the temporary file. Throws std::logic_error after commit().
  void write(std::string_view bytes) {
    require_open("write");
    if (buffer_.size() + bytes.size() > buffer_capacity) {
      flush();
      if (bytes.size() >= buffer_capacity) {
        write_all(bytes);  // too big to be worth copying into the buffer
        return;
      }
    }
    buffer_ += bytes;
  }

  /// Flushes everything to disk and renames the temporary file onto `path()`. After a throw the
  /// file is not committed and the destructor removes the temporary file.
  void commit() {
    require_open("commit");
    flush();
    // fsync before rename: otherwise a crash soon after could leave the new name pointing at a
    // file whose data never reached the disk (an empty file after reboot on some file systems).
    while (::fsync(fd_) != 0) {
      if (errno != EINTR) throw detail::io_error("sync", temp_, errno);
    }
    // close() can report a deferred write error (NFS); such a file must not replace a good one.
    // It is not retried on EINTR: on Linux the descriptor is released either way.
    const int fd = std::exchange(fd_, -1);
    if (::close(fd) != 0) throw detail::io_error("close", temp_, errno);
    if (::rename(temp_.c_str(), path_.c_str()) != 0) {
      const int err = errno;
      throw detail::io_error("rename '" + temp_.string() + "' onto", path_, err);
    }
    committed_ = true;
    detail::fsync_directory(path_.parent_path());
  }

  /// True once commit() has succeeded.
  [[nodiscard]] bool committed() const noexcept { return committed_; }
  /// The final name.
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  /// The temporary name written until commit().
  [[nodiscard]] const std::filesystem::path& temp_path() const noexcept { return temp_; }

 private:
  void require_open(const char* what) const {
    if (fd_ < 0) {
      throw std::logic_error(std::string("sphmix: AtomicFile::") + what + " on '" + path_.string() +
                             "' after commit or move");
    }
  }

  void flush() {
    write_all(buffer_);
    buffer_.clear();
  }

  void write_all(std::string_view bytes) {
    while (!bytes.empty()) {
      const ::ssize_t n = ::write(fd_, bytes.data(), bytes.size());
      if (n < 0) {
        if (errno == EINTR) continue;
        throw detail::io_error("write", temp_, errno);
      }
      bytes.remove_prefix(static_cast<std::size_t>(n));
    }
  }

  std::filesystem::path path_;
  std::filesystem::path temp_;
  std::string buffer_;
  int fd_ = -1;
  bool committed_ = false;
};

/// Replaces the file at `path` with `content` atomically (see AtomicFile).
inline void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  AtomicFile file(path);
  file.write(content);
  file.commit();
}

}  // namespace sphmix
