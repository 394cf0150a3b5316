#pragma once
// granwave's HDF5 file driver for the files it writes: plain pread/pwrite on one file descriptor,
// and no call of libhdf5 into it ever fails. A failed write (a full disk) is recorded for the
// writer instead, and that block and every later one are kept in memory so that the file stays
// whole for libhdf5 to the end: it closes cleanly, and the writer then reports the failure and
// drops the file.
//
// Why: a failure that reaches libhdf5 on write or close leaves the file half-destroyed inside it,
// where any later call crashes (H5close's at exit included). The core driver avoided that by making
// the whole file in memory first, which cost one more copy of a checkpoint (a few hundred bytes
// per particle) at each write. This driver writes the file as it goes, holding nothing.
#include <hdf5.h>

#include <string>

namespace granwave::h5 {

// A new file access property list (the caller closes it) for this driver. The first failure on a
// file opened with it (e.g. "No space left on device") is put into *failure, which must outlive the
// file; *failure stays empty while everything succeeds.
hid_t disk_driver_access(std::string* failure);

}  // namespace granwave::h5
