#pragma once
/**
 * @file
 * Raw binary writing and reading of trivially copyable values, strings and
 * vectors, for checkpoints: the bytes are restored exactly, so a resumed run
 * computes with the same numbers. A vector or a string is its element count
 * (std::uint64_t) followed by its elements. Checkpoints are read by the build
 * that wrote them (same layout and byte order); read errors throw
 * std::runtime_error.
 */

#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace cosserat
{
template <typename T>
void write_raw(std::ostream& out, const T& value)
{
  static_assert(std::is_trivially_copyable_v<T>);
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

template <typename T>
void read_raw(std::istream& in, T& value)
{
  static_assert(std::is_trivially_copyable_v<T>);
  in.read(reinterpret_cast<char*>(&value), sizeof(T));
  if (!in)
    throw std::runtime_error("the checkpoint is truncated");
}

template <typename T>
void write_raw(std::ostream& out, const std::vector<T>& v)
{
  static_assert(std::is_trivially_copyable_v<T>);
  const std::uint64_t n = v.size();
  write_raw(out, n);
  out.write(reinterpret_cast<const char*>(v.data()),
            static_cast<std::streamsize>(n * sizeof(T)));
}

template <typename T>
void read_raw(std::istream& in, std::vector<T>& v)
{
  static_assert(std::is_trivially_copyable_v<T>);
  std::uint64_t n = 0;
  read_raw(in, n);
  // A size beyond what the stream can hold is a damaged file, not a request
  // to allocate.
  if (n > (std::uint64_t(1) << 40) / sizeof(T))
    throw std::runtime_error("the checkpoint is damaged (a vector of " +
                             std::to_string(n) + " elements)");
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!in)
    throw std::runtime_error("the checkpoint is truncated");
}

inline void write_raw(std::ostream& out, const std::string& s)
{
  write_raw(out, std::vector<char>(s.begin(), s.end()));
}

inline void read_raw(std::istream& in, std::string& s)
{
  std::vector<char> v;
  read_raw(in, v);
  s.assign(v.begin(), v.end());
}

/**
 * 64-bit FNV-1a hash of @p size bytes: the checksum of checkpoint files. A
 * change of any one byte always changes it (each step is a bijection of the
 * state); two different files collide with probability about 2^-64.
 */
inline std::uint64_t checksum64(const void* data, std::size_t size,
                                std::uint64_t h = 1469598103934665603ULL)
{
  const auto* c = static_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < size; ++k)
  {
    h ^= c[k];
    h *= 1099511628211ULL;
  }
  return h;
}

inline std::uint64_t checksum64(const std::string& s)
{
  return checksum64(s.data(), s.size());
}
} // namespace cosserat
