#include "io/h5_vlen.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "core/error.hpp"

namespace ta::io::h5 {
namespace {

// The memory type that receives a variable-length element's on-disk bytes unchanged.
constexpr const char* kRawTag = "touchaffect: raw variable-length string reference";

// A soft conversion from any variable-length string to our tagged opaque type of the same size:
// the bytes libhdf5 hands over are the element's disk form, so converting is doing nothing.
herr_t keepRawBytes(hid_t src, hid_t dst, H5T_cdata_t* cdata, size_t, size_t, size_t, void*, void*,
                    hid_t) {
  switch (cdata->command) {
    case H5T_CONV_INIT: {
      if (H5Tis_variable_str(src) <= 0 || H5Tget_class(dst) != H5T_OPAQUE) return -1;
      char* tag = H5Tget_tag(dst);
      const bool ours = tag && std::strcmp(tag, kRawTag) == 0;
      H5free_memory(tag);
      if (!ours || H5Tget_size(src) != H5Tget_size(dst)) return -1;
      cdata->need_bkg = H5T_BKG_NO;
      return 0;
    }
    case H5T_CONV_CONV:
    case H5T_CONV_FREE:
      return 0;
    default:
      return -1;
  }
}

void registerRawConversion() {
  static std::once_flag once;
  std::call_once(once, [] {
    const hid_t src = H5Tcopy(H5T_C_S1);
    H5Tset_size(src, H5T_VARIABLE);
    const hid_t dst = H5Tcreate(H5T_OPAQUE, 16);
    H5Tset_tag(dst, kRawTag);
    H5Tregister(H5T_PERS_SOFT, "ta_vlen_string_raw", src, dst, keepRawBytes);
    H5Tclose(dst);
    H5Tclose(src);
  });
}

uint64_t decodeLE(const unsigned char* p, size_t bytes) {
  uint64_t v = 0;
  for (size_t i = bytes; i-- > 0;)
    v = (v << 8) | p[i];
  return v;
}

// Format spec, "Global Heap Collection" / "Global Heap Object": everything is 8-byte aligned.
constexpr uint64_t align8(uint64_t x) {
  return (x + 7) & ~uint64_t(7);
}

struct Type {
  hid_t id;
  ~Type() {
    if (id >= 0) H5Tclose(id);
  }
};

}  // namespace

VlenStringReader::VlenStringReader(hid_t file, std::string path)
    : file_(file), path_(std::move(path)) {}

void VlenStringReader::init(const std::string& where) {
  if (initialised_) return;
  registerRawConversion();
  const hid_t fcpl = H5Fget_create_plist(file_);
  hsize_t userBlock = 0;
  const bool ok = fcpl >= 0 && H5Pget_sizes(fcpl, &sizeofAddr_, &sizeofSize_) >= 0 &&
                  H5Pget_userblock(fcpl, &userBlock) >= 0;
  if (fcpl >= 0) H5Pclose(fcpl);
  if (!ok || (sizeofAddr_ != 2 && sizeofAddr_ != 4 && sizeofAddr_ != 8) ||
      (sizeofSize_ != 2 && sizeofSize_ != 4 && sizeofSize_ != 8))
    throw InputError(where, "cannot determine the file's address and length sizes");
  base_ = userBlock;
  std::error_code ec;
  fileSize_ = std::filesystem::file_size(path_, ec);
  if (ec) throw InputError(where, "cannot determine the file's size");
  in_.open(path_, std::ios::binary);
  if (!in_) throw InputError(where, "cannot open the file to read its strings");
  initialised_ = true;
}

hid_t VlenStringReader::rawType(const std::string& where) {
  init(where);
  const hid_t t = H5Tcreate(H5T_OPAQUE, 4 + sizeofAddr_ + 4);
  if (t < 0 || H5Tset_tag(t, kRawTag) < 0) {
    if (t >= 0) H5Tclose(t);
    throw InputError(where, "cannot set up the variable-length string reader");
  }
  return t;
}

uint64_t VlenStringReader::diskElementBytes(const std::string& where) {
  init(where);
  return 4 + sizeofAddr_ + 4;
}

std::vector<std::string> VlenStringReader::readAttribute(hid_t attr, size_t n,
                                                         const std::string& where) {
  const Type type{rawType(where)};
  std::vector<unsigned char> raw(n * H5Tget_size(type.id));
  if (n > 0 && H5Aread(attr, type.id, raw.data()) < 0)
    throw InputError(where, "cannot read the variable-length string's reference");
  return decode(raw, n, where);
}

std::vector<std::string> VlenStringReader::readDataset(hid_t dataset, size_t n,
                                                       const std::string& where) {
  const Type type{rawType(where)};
  std::vector<unsigned char> raw(n * H5Tget_size(type.id));
  if (n > 0 && H5Dread(dataset, type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0)
    throw InputError(where, "cannot read the variable-length strings' references");
  return decode(raw, n, where);
}

std::vector<std::string> VlenStringReader::decode(const std::vector<unsigned char>& raw, size_t n,
                                                  const std::string& where) {
  const size_t stride = 4 + sizeofAddr_ + 4;
  std::vector<std::string> out(n);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char* p = raw.data() + i * stride;
    const uint64_t length = decodeLE(p, 4);
    const uint64_t address = decodeLE(p + 4, sizeofAddr_);
    const uint64_t index = decodeLE(p + 4 + sizeofAddr_, 4);
    const std::string at = n == 1 ? where : where + "[" + std::to_string(i) + "]";
    if (address == 0) {  // libhdf5's null string
      if (length != 0)
        throw InputError(
            at, "string of " + std::to_string(length) + " bytes without data; the file is damaged");
      continue;
    }
    const Collection& c = collection(address, at);
    const auto it = c.objects.find(uint32_t(std::min<uint64_t>(index, UINT32_MAX)));
    if (index == 0 || it == c.objects.end())
      throw InputError(at, "string refers to object " + std::to_string(index) +
                               " of the global heap at address " + std::to_string(address) +
                               ", which has no such object; the file is damaged");
    if (length > it->second.second)
      throw InputError(at, "string of " + std::to_string(length) + " bytes, but its object " +
                               std::to_string(index) + " in the global heap at address " +
                               std::to_string(address) + " holds " +
                               std::to_string(it->second.second) + "; the file is damaged");
    const char* s = c.bytes.data() + it->second.first;
    out[i].assign(s, strnlen(s, size_t(length)));  // a C string, as libhdf5 would return it
  }
  return out;
}

const VlenStringReader::Collection& VlenStringReader::collection(uint64_t address,
                                                                 const std::string& where) {
  const std::string heap = "the global heap at address " + std::to_string(address);
  if (address > fileSize_ || base_ > fileSize_ - address)
    throw InputError(where, heap + " lies beyond the end of the file; the file is damaged");
  const uint64_t offset = base_ + address;
  if (auto it = cache_.find(offset); it != cache_.end()) return it->second;

  const uint64_t headerSize = align8(4 + 1 + 3 + sizeofSize_);
  const uint64_t objectHeader = align8(2 + 2 + 4 + sizeofSize_);
  auto damaged = [&](const std::string& what) -> InputError {
    return InputError(where, heap + " " + what + "; the file is damaged");
  };
  if (fileSize_ - offset < headerSize) throw damaged("is cut off by the end of the file");
  unsigned char header[24] = {};
  in_.clear();
  in_.seekg(std::streamoff(offset));
  if (!in_.read(reinterpret_cast<char*>(header), std::streamsize(headerSize)))
    throw damaged("cannot be read");
  if (std::memcmp(header, "GCOL", 4) != 0) throw damaged("is not a heap collection (no GCOL)");
  if (header[4] != 1) throw damaged("has version " + std::to_string(header[4]) + ", expected 1");
  const uint64_t size = decodeLE(header + 8, sizeofSize_);
  if (size < headerSize || size > fileSize_ - offset)
    throw damaged("declares " + std::to_string(size) + " bytes, more than the file holds");
  // Valid collections never overlap; refusing overlaps also bounds the cache by the file size.
  auto next = cache_.lower_bound(offset);
  if ((next != cache_.end() && next->first < offset + size) ||
      (next != cache_.begin() && std::prev(next)->second.end > offset))
    throw damaged("overlaps another heap collection");

  Collection c;
  c.end = offset + size;
  c.bytes.resize(size_t(size));
  in_.seekg(std::streamoff(offset));
  if (!in_.read(c.bytes.data(), std::streamsize(size))) throw damaged("cannot be read");
  const auto* b = reinterpret_cast<const unsigned char*>(c.bytes.data());
  uint64_t p = headerSize;
  while (size - p >= objectHeader) {  // a tail too small for an object header is free space
    const uint32_t index = uint32_t(decodeLE(b + p, 2));
    const uint64_t objectSize = decodeLE(b + p + 8, sizeofSize_);
    // Object 0 is the free space; its size includes its header. Others are padded to 8 bytes.
    const uint64_t need =
        index == 0 ? objectSize
                   : (objectSize > size ? UINT64_MAX : objectHeader + align8(objectSize));
    if (need < objectHeader || need > size - p)
      throw damaged("has an object of " + std::to_string(objectSize) + " bytes at offset " +
                    std::to_string(p) + " that does not fit in its " + std::to_string(size) +
                    " bytes");
    if (index != 0 &&
        !c.objects.emplace(index, std::pair{size_t(p + objectHeader), size_t(objectSize)}).second)
      throw damaged("has object " + std::to_string(index) + " twice");
    p += need;
  }
  return cache_.emplace(offset, std::move(c)).first->second;
}

}  // namespace ta::io::h5
