#pragma once
// Variable-length HDF5 strings read without libhdf5 ever reading the global heap they live in.
//
// libhdf5 1.10.8 (Debian 12) trusts the global heap: a corrupt collection makes H5Aread/H5Dread of
// a variable-length string memcpy with a length taken from the file (docs/reliability.md, finding
// 3), and a corrupt object index reads past its own tables. h5py writes variable-length strings by
// default, and so did TouchAffect before format 1's writer switched to fixed-length strings, so
// rejecting them is not an option. Instead the element's on-disk form (sequence length, heap
// collection address, object index) is fetched through a no-op type conversion registered with
// H5Tregister, and the collection is read from the file and bounds-checked here. The caller holds
// the lock that serialises all HDF5 calls.
#include <hdf5.h>

#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace ta::io::h5 {

class VlenStringReader {
 public:
  // file: the open HDF5 file; path: its path on disk (read directly for the heap).
  VlenStringReader(hid_t file, std::string path);

  // The n strings of a variable-length string attribute or dataset. `where` names the object
  // for messages ("file.h5:/trials/id"). Throws InputError on anything malformed.
  std::vector<std::string> readAttribute(hid_t attr, size_t n, const std::string& where);
  std::vector<std::string> readDataset(hid_t dataset, size_t n, const std::string& where);
  // Bytes an element takes in the file (length, heap address, object index).
  uint64_t diskElementBytes(const std::string& where);

 private:
  struct Collection {
    uint64_t end = 0;                                       // file offset one past the collection
    std::vector<char> bytes;                                // the whole collection
    std::map<uint32_t, std::pair<size_t, size_t>> objects;  // index -> (offset in bytes, size)
  };

  void init(const std::string& where);
  hid_t rawType(const std::string& where);
  std::vector<std::string> decode(const std::vector<unsigned char>& raw, size_t n,
                                  const std::string& where);
  const Collection& collection(uint64_t address, const std::string& where);

  hid_t file_;
  std::string path_;
  bool initialised_ = false;
  size_t sizeofAddr_ = 0, sizeofSize_ = 0;
  uint64_t base_ = 0, fileSize_ = 0;
  std::ifstream in_;
  std::map<uint64_t, Collection> cache_;  // by file offset; collections never overlap
};

}  // namespace ta::io::h5
