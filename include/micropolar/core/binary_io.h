#pragma once

#include <array>
#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace micropolar::binary
{
  /**
   * Bit-exact binary writing and reading of the state a checkpoint holds:
   * trivially copyable values, strings, vectors and pairs of them. Used
   * with the same build on the same machine (no byte-order conversion);
   * a short or failed read throws.
   */
  template <typename T>
  std::enable_if_t<std::is_trivially_copyable_v<T>> write(std::ostream &out, const T &value)
  {
    out.write(reinterpret_cast<const char *>(&value), sizeof(T));
  }

  inline void write(std::ostream &out, const std::string &text)
  {
    write(out, std::uint64_t(text.size()));
    out.write(text.data(), text.size());
  }

  template <typename A, typename B>
  std::enable_if_t<!std::is_trivially_copyable_v<std::pair<A, B>>>
  write(std::ostream &out, const std::pair<A, B> &value)
  {
    write(out, value.first);
    write(out, value.second);
  }

  template <typename T>
  void write(std::ostream &out, const std::vector<T> &values)
  {
    write(out, std::uint64_t(values.size()));
    for (const auto &v : values)
      write(out, v);
  }

  template <typename T>
  std::enable_if_t<std::is_trivially_copyable_v<T>> read(std::istream &in, T &value)
  {
    in.read(reinterpret_cast<char *>(&value), sizeof(T));
    if (!in)
      throw std::runtime_error("checkpoint: unexpected end of the file");
  }

  inline void read(std::istream &in, std::string &text)
  {
    std::uint64_t n = 0;
    read(in, n);
    text.resize(n);
    in.read(text.data(), n);
    if (!in)
      throw std::runtime_error("checkpoint: unexpected end of the file");
  }

  template <typename A, typename B>
  std::enable_if_t<!std::is_trivially_copyable_v<std::pair<A, B>>> read(std::istream    &in,
                                                                        std::pair<A, B> &value)
  {
    read(in, value.first);
    read(in, value.second);
  }

  template <typename T>
  void read(std::istream &in, std::vector<T> &values)
  {
    std::uint64_t n = 0;
    read(in, n);
    values.resize(n);
    for (auto &v : values)
      read(in, v);
  }
  /**
   * The two sides of one list of fields: a checkpoint names its fields once,
   * in a function called with a Writer to save and with a Reader to load,
   * so that saving and loading cannot drift apart.
   */
  struct Writer
  {
    std::ostream &out;

    template <typename... T>
    void operator()(const T &...values) const
    {
      (write(out, values), ...);
    }
  };

  struct Reader
  {
    std::istream &in;

    template <typename... T>
    void operator()(T &...values) const
    {
      (read(in, values), ...);
    }
  };
} // namespace micropolar::binary
