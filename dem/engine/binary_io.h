#pragma once
/**
 * @file
 * Raw binary reading and writing of trivially copyable values and vectors,
 * for checkpoints: the bytes are restored exactly, so a resumed run computes
 * with the same numbers. Checkpoints are read by the build that wrote them
 * (same layout and byte order); read errors throw std::runtime_error.
 */

#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace cosserat::dem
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
} // namespace cosserat::dem
