#pragma once
/**
 * @file
 * Raw binary writing and reading of scalars, strings and vectors, for the
 * checkpoint archive. Doubles are written bit for bit, so a restart repeats
 * the run exactly.
 */

#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace cosserat::binary
{
template <typename T>
void put(std::ostream& out, const T& x)
{
  static_assert(std::is_trivially_copyable_v<T>);
  out.write(reinterpret_cast<const char*>(&x), sizeof(T));
}

inline void put(std::ostream& out, const std::string& s)
{
  put(out, std::uint64_t(s.size()));
  out.write(s.data(), std::streamsize(s.size()));
}

template <typename T>
void put(std::ostream& out, const std::vector<T>& v)
{
  put(out, std::uint64_t(v.size()));
  for (const auto& x : v)
    put(out, x);
}

template <typename T>
void get(std::istream& in, T& x)
{
  static_assert(std::is_trivially_copyable_v<T>);
  in.read(reinterpret_cast<char*>(&x), sizeof(T));
  if (!in)
    throw std::runtime_error("the checkpoint archive ends early");
}

inline void get(std::istream& in, std::string& s)
{
  std::uint64_t n = 0;
  get(in, n);
  if (n > (std::uint64_t(1) << 34))
    throw std::runtime_error("the checkpoint archive is corrupt");
  s.resize(n);
  in.read(s.data(), std::streamsize(n));
  if (!in)
    throw std::runtime_error("the checkpoint archive ends early");
}

template <typename T>
void get(std::istream& in, std::vector<T>& v)
{
  std::uint64_t n = 0;
  get(in, n);
  if (n > (std::uint64_t(1) << 34))
    throw std::runtime_error("the checkpoint archive is corrupt");
  v.resize(n);
  for (auto& x : v)
    get(in, x);
}
} // namespace cosserat::binary
