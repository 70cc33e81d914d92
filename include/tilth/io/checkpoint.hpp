#pragma once
// Checkpoint files: the whole state of a simulation (and whatever a program adds after it) as
// binary, read back bit for bit. One list of fields per type serves both directions: a type
// names its state once in `template <class Archive> void checkpoint(Archive& a)`, and the
// writer reads the fields where the reader assigns them (the writer never changes them).
//
// File: "TILTHCKP", format version (u32), byte-order mark (u32), payload size (u64), payload,
// FNV-1a 64 of the payload. Host byte order (a file from a machine of the other order is
// refused). Written whole (write then rename, io/atomic_file.hpp); a truncated, damaged or
// foreign file is refused with a checkpoint_error naming the file and what is wrong.
// docs/checkpoints.md lists what is saved and what the program must set up again.
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tilth/io/atomic_file.hpp"

namespace tilth::io {

class checkpoint_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
inline constexpr char checkpoint_magic[8] = {'T', 'I', 'L', 'T', 'H', 'C', 'K', 'P'};
inline constexpr std::uint32_t checkpoint_version = 2;
inline constexpr std::uint32_t byte_order_mark = 0x01020304u;

inline std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

template <class T>
inline constexpr bool is_eigen_fixed = false;
template <class S, int R, int C, int O, int MR, int MC>
inline constexpr bool is_eigen_fixed<Eigen::Matrix<S, R, C, O, MR, MC>> = R > 0 && C > 0;
template <class T>
inline constexpr bool is_vector = false;
template <class T, class A>
inline constexpr bool is_vector<std::vector<T, A>> = true;
template <class T>
inline constexpr bool is_array = false;
template <class T, std::size_t N>
inline constexpr bool is_array<std::array<T, N>> = true;
template <class T>
inline constexpr bool is_pair = false;
template <class A, class B>
inline constexpr bool is_pair<std::pair<A, B>> = true;
template <class T>
inline constexpr bool is_tuple = false;
template <class... T>
inline constexpr bool is_tuple<std::tuple<T...>> = true;
template <class T>
inline constexpr bool is_optional = false;
template <class T>
inline constexpr bool is_optional<std::optional<T>> = true;
template <class T>
inline constexpr bool is_plain = (std::is_arithmetic_v<T> || std::is_enum_v<T>)&&!std::is_same_v<T, bool>;
template <class>
inline constexpr bool unsupported = false;

/// One value through archive a (writer or reader), by its kind.
template <class Archive, class T>
void transfer(Archive& a, T& v) {
  if constexpr (requires { v.checkpoint(a); }) {
    v.checkpoint(a);
  } else if constexpr (std::is_same_v<T, bool>) {
    std::uint8_t byte = v ? 1 : 0;
    a.raw(&byte, 1);
    if constexpr (Archive::loading) {
      if (byte > 1) a.fail("a flag that is neither 0 nor 1");
      v = byte == 1;
    }
  } else if constexpr (is_plain<T>) {
    a.raw(&v, sizeof(T));
  } else if constexpr (std::is_empty_v<T>) {
  } else if constexpr (is_eigen_fixed<T>) {
    a.raw(v.data(), sizeof(typename T::Scalar) * static_cast<std::size_t>(v.size()));
  } else if constexpr (std::is_same_v<T, Eigen::Quaterniond>) {
    a.raw(v.coeffs().data(), 4 * sizeof(double));
  } else if constexpr (std::is_same_v<T, std::string>) {
    std::uint64_t n = v.size();
    a.raw(&n, sizeof n);
    if constexpr (Archive::loading) v.resize(a.checked_count(n, 1));
    a.raw(v.data(), v.size());
  } else if constexpr (is_vector<T>) {
    using U = typename T::value_type;
    std::uint64_t n = v.size();
    a.raw(&n, sizeof n);
    if constexpr (Archive::loading) v.resize(a.checked_count(n, is_plain<U> ? sizeof(U) : std::is_empty_v<U> ? 0 : 1));
    if constexpr (is_plain<U>)
      a.raw(v.data(), sizeof(U) * v.size());
    else
      for (auto& x : v) transfer(a, x);
  } else if constexpr (is_array<T>) {
    for (auto& x : v) transfer(a, x);
  } else if constexpr (is_pair<T>) {
    transfer(a, v.first);
    transfer(a, v.second);
  } else if constexpr (is_tuple<T>) {
    std::apply([&](auto&... x) { (transfer(a, x), ...); }, v);
  } else if constexpr (is_optional<T>) {
    bool present = v.has_value();
    transfer(a, present);
    if constexpr (Archive::loading) {
      if (present && !v) v.emplace();
      if (!present) v.reset();
    }
    if (present) transfer(a, *v);
  } else if constexpr (std::is_same_v<T, std::mt19937_64>) {
    // The standard specifies the engine's text form: the same state with every library.
    std::string text;
    if constexpr (!Archive::loading) {
      std::ostringstream out;
      out << v;
      text = out.str();
    }
    transfer(a, text);
    if constexpr (Archive::loading) {
      std::istringstream in(text);
      in >> v;
      if (!in) a.fail("a random stream's state that does not read");
    }
  } else {
    static_assert(unsupported<T>, "checkpoint: give this type a `template <class Archive> void checkpoint(Archive&)`");
  }
}
}  // namespace detail

/// Collects a checkpoint in memory; save() writes it whole.
class checkpoint_writer {
 public:
  static constexpr bool loading = false;

  /// Each value in turn (read, never changed: the references are non-const only so that one
  /// field list serves both directions).
  template <class... T>
  checkpoint_writer& operator()(T&... values) {
    (detail::transfer(*this, values), ...);
    return *this;
  }
  /// A named mark: the reader checks it, so a file read by the wrong code fails there, by name.
  void section(std::string_view name) {
    std::string text(name);
    detail::transfer(*this, text);
  }
  /// Checks that the reader's value equals ours (counts of walls, materials, ...): written here.
  template <class T>
  void expect(std::string_view, const T& value) {
    T copy = value;
    detail::transfer(*this, copy);
  }

  void raw(const void* data, std::size_t size) {
    if (size > 0) bytes_.append(static_cast<const char*>(data), size);
  }
  [[noreturn]] void fail(const std::string& what) const { throw checkpoint_error("checkpoint: " + what); }
  [[nodiscard]] std::size_t checked_count(std::uint64_t n, std::size_t) const { return static_cast<std::size_t>(n); }

  [[nodiscard]] const std::string& payload() const noexcept { return bytes_; }

  /// The file's bytes: header, payload, checksum.
  [[nodiscard]] std::string file_bytes() const {
    std::string out(detail::checkpoint_magic, sizeof detail::checkpoint_magic);
    const auto put = [&out](auto value) { out.append(reinterpret_cast<const char*>(&value), sizeof value); };
    put(detail::checkpoint_version);
    put(detail::byte_order_mark);
    put(static_cast<std::uint64_t>(bytes_.size()));
    out += bytes_;
    put(detail::fnv1a(bytes_));
    return out;
  }
  /// Writes the file whole (to path.partial, then renamed over path).
  void save(const std::filesystem::path& path) const {
    const std::string bytes = file_bytes();
    write_file_atomically(
        path, [&](std::ostream& out) { out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
  }

 private:
  std::string bytes_;
};

/// Reads a checkpoint written by checkpoint_writer, checking its header and checksum first.
class checkpoint_reader {
 public:
  static constexpr bool loading = true;

  /// Reads and checks the file at `path`.
  explicit checkpoint_reader(const std::filesystem::path& path) : name_(path.string()) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw checkpoint_error("checkpoint '" + name_ + "': cannot open it for reading");
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw checkpoint_error("checkpoint '" + name_ + "': reading it failed");
    open(std::move(bytes));
  }
  /// Reads the bytes of a file (checkpoint_writer::file_bytes); `name` names it in errors.
  checkpoint_reader(std::string file_bytes, std::string name) : name_(std::move(name)) { open(std::move(file_bytes)); }

  template <class... T>
  checkpoint_reader& operator()(T&... values) {
    (detail::transfer(*this, values), ...);
    return *this;
  }
  void section(std::string_view name) {
    std::string found;
    detail::transfer(*this, found);
    if (found != name) fail("expected the section '" + std::string(name) + "', found '" + found.substr(0, 80) + "'");
    section_ = name;
  }
  /// The value the writer wrote must equal `value` (the simulation this file is loaded into
  /// must be set up as the one that wrote it).
  template <class T>
  void expect(std::string_view what, const T& value) {
    T saved{};
    detail::transfer(*this, saved);
    if (saved != value) {
      std::ostringstream text;
      text << "written for " << what << " " << saved << ", but this simulation has " << value
           << " (set it up as the run that wrote the checkpoint)";
      fail(text.str());
    }
  }

  void raw(void* data, std::size_t size) {
    if (size > payload_.size() - position_) fail("truncated (" + std::to_string(size) + " bytes wanted)");
    if (size > 0) std::memcpy(data, payload_.data() + position_, size);
    position_ += size;
  }
  /// n elements of at least `each` bytes must fit in what is left (a damaged count cannot ask
  /// for a huge allocation).
  [[nodiscard]] std::size_t checked_count(std::uint64_t n, std::size_t each) const {
    const std::size_t left = payload_.size() - position_;
    if (each > 0 ? n > left / each : n > left)
      fail("a count of " + std::to_string(n) + " that the file's " + std::to_string(left) +
           " remaining bytes cannot hold");
    return static_cast<std::size_t>(n);
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw checkpoint_error("checkpoint '" + name_ + "'" + (section_.empty() ? "" : " (section " + section_ + ")") +
                           ": " + what);
  }
  /// Everything read: a file with bytes left over was not written by this code.
  void finish() const {
    if (position_ != payload_.size())
      fail(std::to_string(payload_.size() - position_) + " bytes left unread (written by other code)");
  }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

 private:
  void open(std::string bytes) {
    constexpr std::size_t header = sizeof detail::checkpoint_magic + 4 + 4 + 8;
    const auto bad = [&](const std::string& what) { throw checkpoint_error("checkpoint '" + name_ + "': " + what); };
    if (bytes.size() < header + 8 || std::memcmp(bytes.data(), detail::checkpoint_magic, 8) != 0)
      bad("not a tilth checkpoint (no TILTHCKP header)");
    std::uint32_t version = 0, order = 0;
    std::uint64_t size = 0, checksum = 0;
    std::memcpy(&version, bytes.data() + 8, 4);
    std::memcpy(&order, bytes.data() + 12, 4);
    std::memcpy(&size, bytes.data() + 16, 8);
    if (order != detail::byte_order_mark) bad("written on a machine of the other byte order");
    if (version != detail::checkpoint_version)
      bad("format version " + std::to_string(version) + ", this build reads version " +
          std::to_string(detail::checkpoint_version));
    if (size != bytes.size() - header - 8)
      bad("truncated or padded: the header says " + std::to_string(size) + " bytes of state, the file holds " +
          std::to_string(bytes.size() - header - 8));
    std::memcpy(&checksum, bytes.data() + header + size, 8);
    payload_ = bytes.substr(header, size);
    if (detail::fnv1a(payload_) != checksum) bad("damaged: its checksum does not match");
  }

  std::string name_;
  std::string payload_;
  std::size_t position_ = 0;
  std::string section_;
};

}  // namespace tilth::io
