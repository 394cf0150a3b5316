// The disk driver (hdf5_disk_driver.hpp), on HDF5 1.10's virtual file layer (H5FD_class_t).
#include "granwave/io/hdf5_disk_driver.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace granwave::h5 {

namespace {

// The driver's part of the access property list: where failures go.
struct DriverInfo {
  std::string* failure = nullptr;
};

struct DiskFile {
  H5FD_t pub{};  // first: libhdf5 passes the file as a pointer to it
  int fd = -1;
  haddr_t eoa = 0, eof = 0;
  std::string* failure = nullptr;
  // After a failed write: the blocks written since (that one included), in order, over the disk.
  bool spilled = false;
  std::vector<std::pair<haddr_t, std::vector<unsigned char>>> spill;
};

DiskFile* as_disk(H5FD_t* f) { return reinterpret_cast<DiskFile*>(f); }
const DiskFile* as_disk(const H5FD_t* f) { return reinterpret_cast<const DiskFile*>(f); }

void record(std::string* sink, std::string what) {
  if (sink && sink->empty()) *sink = std::move(what);
}

void* info_copy(const void* info) { return new DriverInfo(*static_cast<const DriverInfo*>(info)); }
herr_t info_free(void* info) {
  delete static_cast<DriverInfo*>(info);
  return 0;
}
void* info_get(H5FD_t* f) { return new DriverInfo{as_disk(f)->failure}; }

H5FD_t* disk_open(const char* name, unsigned flags, hid_t access, haddr_t maxaddr) {
  const auto* info = static_cast<const DriverInfo*>(H5Pget_driver_info(access));
  std::string* sink = info ? info->failure : nullptr;
  if (name == nullptr || maxaddr == 0 || maxaddr == HADDR_UNDEF) {
    record(sink, "no file name or address space");
    return nullptr;
  }
  int mode = (flags & H5F_ACC_RDWR) ? O_RDWR : O_RDONLY;
  if (flags & H5F_ACC_TRUNC) mode |= O_TRUNC;
  if (flags & H5F_ACC_CREAT) mode |= O_CREAT;
  if (flags & H5F_ACC_EXCL) mode |= O_EXCL;
  const int fd = ::open(name, mode | O_CLOEXEC, 0666);
  if (fd < 0) {
    record(sink, fmt::format("cannot open {}: {}", name, std::strerror(errno)));
    return nullptr;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    record(sink, fmt::format("cannot read the size of {}: {}", name, std::strerror(errno)));
    ::close(fd);
    return nullptr;
  }
  auto* file = new DiskFile;
  file->fd = fd;
  file->eof = static_cast<haddr_t>(st.st_size);
  file->failure = sink;
  return &file->pub;
}

herr_t disk_close(H5FD_t* f) {
  DiskFile* file = as_disk(f);
  if (::close(file->fd) != 0) record(file->failure, fmt::format("closing failed: {}", std::strerror(errno)));
  delete file;
  return 0;
}

herr_t disk_query(const H5FD_t*, unsigned long* flags) {
  // as the sec2 driver: libhdf5 gathers small metadata and raw data into larger writes
  if (flags) {
    *flags = H5FD_FEAT_AGGREGATE_METADATA | H5FD_FEAT_ACCUMULATE_METADATA | H5FD_FEAT_DATA_SIEVE |
             H5FD_FEAT_AGGREGATE_SMALLDATA;
  }
  return 0;
}

haddr_t disk_get_eoa(const H5FD_t* f, H5FD_mem_t) { return as_disk(f)->eoa; }
herr_t disk_set_eoa(H5FD_t* f, H5FD_mem_t, haddr_t addr) {
  as_disk(f)->eoa = addr;
  return 0;
}
haddr_t disk_get_eof(const H5FD_t* f, H5FD_mem_t) { return as_disk(f)->eof; }

herr_t disk_get_handle(H5FD_t* f, hid_t, void** handle) {
  if (handle == nullptr) return -1;
  *handle = &as_disk(f)->fd;
  return 0;
}

// Reads what the file holds; past its end, and after a failed read, zeros (recorded: the file is
// dropped anyway); then the spilled blocks over it, oldest first.
herr_t disk_read(H5FD_t* f, H5FD_mem_t, hid_t, haddr_t addr, size_t size, void* buffer) {
  DiskFile* file = as_disk(f);
  auto* out = static_cast<unsigned char*>(buffer);
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::pread(file->fd, out + done, size - done, static_cast<off_t>(addr + done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) record(file->failure, fmt::format("reading back failed: {}", std::strerror(errno)));
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  std::memset(out + done, 0, size - done);
  for (const auto& [at, bytes] : file->spill) {
    const haddr_t lo = std::max<haddr_t>(at, addr), hi = std::min<haddr_t>(at + bytes.size(), addr + size);
    if (lo < hi) std::memcpy(out + (lo - addr), bytes.data() + (lo - at), hi - lo);
  }
  return 0;
}

herr_t disk_write(H5FD_t* f, H5FD_mem_t, hid_t, haddr_t addr, size_t size, const void* buffer) {
  DiskFile* file = as_disk(f);
  const auto* in = static_cast<const unsigned char*>(buffer);
  if (!file->spilled) {
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = ::pwrite(file->fd, in + done, size - done, static_cast<off_t>(addr + done));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        record(file->failure, std::strerror(n < 0 ? errno : ENOSPC));
        file->spilled = true;
        break;
      }
      done += static_cast<std::size_t>(n);
    }
  }
  if (file->spilled) file->spill.emplace_back(addr, std::vector<unsigned char>(in, in + size));
  file->eof = std::max<haddr_t>(file->eof, addr + size);
  return 0;
}

// The file ends where libhdf5's allocation ends (as sec2's does).
herr_t disk_truncate(H5FD_t* f, hid_t, hbool_t) {
  DiskFile* file = as_disk(f);
  if (file->eof == file->eoa) return 0;
  if (!file->spilled && ::ftruncate(file->fd, static_cast<off_t>(file->eoa)) != 0) {
    record(file->failure, fmt::format("setting the file's length failed: {}", std::strerror(errno)));
    file->spilled = true;
  }
  file->eof = file->eoa;
  return 0;
}

// The driver, in H5FD_class_t's order; what it leaves out (superblock and transfer properties,
// flush, locking, its own allocator) libhdf5 does without.
const H5FD_class_t kDiskDriver{
    .name = "granwave-disk",
    .maxaddr = (haddr_t{1} << 62) - 1,  // within off_t
    .fc_degree = H5F_CLOSE_STRONG,      // closed when H5Fclose returns: the failure sink is still there
    .fapl_size = sizeof(DriverInfo),
    .fapl_get = info_get,
    .fapl_copy = info_copy,
    .fapl_free = info_free,
    .open = disk_open,
    .close = disk_close,
    .query = disk_query,
    .get_eoa = disk_get_eoa,
    .set_eoa = disk_set_eoa,
    .get_eof = disk_get_eof,
    .get_handle = disk_get_handle,
    .read = disk_read,
    .write = disk_write,
    .truncate = disk_truncate,
    .fl_map = H5FD_FLMAP_DICHOTOMY,
};

// Registered once, and again if libhdf5 was closed and reopened since (its ids are then gone) or
// an earlier registration failed.
hid_t driver_id() {
  static std::mutex guard;
  static hid_t id = -1;
  const std::lock_guard<std::mutex> lock(guard);
  if (id < 0 || H5Iis_valid(id) <= 0) id = H5FDregister(&kDiskDriver);
  return id;
}

}  // namespace

hid_t disk_driver_access(std::string* failure) {
  const hid_t access = H5Pcreate(H5P_FILE_ACCESS);
  const DriverInfo info{failure};
  const hid_t id = driver_id();
  if (access < 0 || id < 0 || H5Pset_driver(access, id, &info) < 0) {
    if (access >= 0) H5Pclose(access);
    return -1;
  }
  return access;
}

}  // namespace granwave::h5
