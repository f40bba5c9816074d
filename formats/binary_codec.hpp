#pragma once
// The record payload encoding: little-endian fixed-width scalars, IEEE doubles, strings and
// sequences as a uint32 length followed by their elements, nested structs inline.  It is what
// the record files store and what DDS topics carry as payload, so both transports share it.
// Decoding trusts no length: a string or sequence count is checked against the payload bytes
// that remain (count x the element's smallest encoding) before anything is allocated for it,
// so a payload of N bytes never allocates more than a small multiple of N.
#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

#include "formats/schema.hpp"

namespace explica::formats {

static_assert(std::endian::native == std::endian::little, "explica's codec assumes a little-endian host");

class DecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The fewest bytes any value of T encodes to: what a sequence count is checked against.
template <class T>
std::size_t min_encoded_size();

namespace detail {
struct MinEncodedSize {
  std::size_t total = 0;
  template <class T>
  void operator()(std::string_view, const T&) {
    total += min_encoded_size<T>();
  }
};
}  // namespace detail

template <class T>
std::size_t min_encoded_size() {
  if constexpr (std::same_as<T, bool>) {
    return 1;
  } else if constexpr (ScalarField<T>) {
    return sizeof(T);
  } else if constexpr (std::same_as<T, std::string> || is_vector<T>::value) {
    return 4;  // the length
  } else {
    static const std::size_t size = [] {
      detail::MinEncodedSize visitor;
      static const T prototype{};
      T::fields(prototype, visitor);
      return visitor.total > 0 ? visitor.total : std::size_t{1};  // an empty struct still costs a count slot
    }();
    return size;
  }
}

class BinaryEncoder {
 public:
  explicit BinaryEncoder(std::string& out) : out_(out) {}

  template <class T>
  void operator()(std::string_view, const T& value) { put(value); }

  template <class T>
  void put(const T& value) {
    if constexpr (std::same_as<T, bool>) {
      out_.push_back(value ? '\1' : '\0');
    } else if constexpr (ScalarField<T>) {
      char bytes[sizeof(T)];
      std::memcpy(bytes, &value, sizeof(T));
      out_.append(bytes, sizeof(T));
    } else if constexpr (std::same_as<T, std::string>) {
      put_length(value.size());
      out_.append(value);
    } else if constexpr (is_vector<T>::value) {
      put_length(value.size());
      if constexpr (ScalarField<typename T::value_type> && !std::same_as<typename T::value_type, bool>) {
        // The same bytes as element by element (little-endian host), in one copy.
        if (!value.empty())
          out_.append(reinterpret_cast<const char*>(value.data()), value.size() * sizeof(typename T::value_type));
      } else {
        for (const auto& element : value) put(element);
      }
    } else {
      T::fields(value, *this);
    }
  }

 private:
  void put_length(std::size_t n) {
    if (n > UINT32_MAX) throw std::length_error("record field longer than 4 GiB");
    put(static_cast<std::uint32_t>(n));
  }
  std::string& out_;
};

class BinaryDecoder {
 public:
  explicit BinaryDecoder(std::string_view in) : in_(in) {}

  template <class T>
  void operator()(std::string_view name, T& value) {
    field_ = name;
    get(value);
  }

  template <class T>
  void get(T& value) {
    if constexpr (std::same_as<T, bool>) {
      std::uint8_t byte = 0;
      get(byte);
      if (byte > 1) fail("boolean byte is neither 0 nor 1");
      value = byte != 0;
    } else if constexpr (ScalarField<T>) {
      need(sizeof(T));
      std::memcpy(&value, in_.data() + pos_, sizeof(T));
      pos_ += sizeof(T);
    } else if constexpr (std::same_as<T, std::string>) {
      const std::uint32_t n = get_length(1);
      value.assign(in_.data() + pos_, n);
      pos_ += n;
    } else if constexpr (is_vector<T>::value) {
      using Element = typename T::value_type;
      if constexpr (ScalarField<Element> && !std::same_as<Element, bool>) {
        const std::uint32_t n = get_length(sizeof(Element));
        value.resize(n);
        if (n) std::memcpy(value.data(), in_.data() + pos_, n * sizeof(Element));
        pos_ += n * sizeof(Element);
      } else {
        // Every element takes at least min_encoded_size bytes (4 for a string, the sum of its
        // fields for a struct), which bounds a corrupt count before allocating.
        const std::uint32_t n = get_length(min_encoded_size<Element>());
        value.resize(n);
        for (auto& element : value) get(element);
      }
    } else {
      T::fields(value, *this);
    }
  }

  void expect_end() const {
    if (pos_ != in_.size()) fail("trailing bytes after the last field");
  }

 private:
  std::uint32_t get_length(std::size_t min_element_size) {
    std::uint32_t n = 0;
    get(n);
    if (static_cast<std::uint64_t>(n) * min_element_size > in_.size() - pos_)
      fail("length " + std::to_string(n) + " exceeds the " + std::to_string(in_.size() - pos_) +
           " bytes left in the record");
    return n;
  }
  void need(std::size_t n) const {
    if (in_.size() - pos_ < n) fail("record ends inside a field");
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw DecodeError("field '" + std::string(field_) + "' at payload byte " + std::to_string(pos_) + ": " + what);
  }

  std::string_view in_;
  std::size_t pos_ = 0;
  std::string_view field_ = "?";
};

template <Structured R>
void encode_record(const R& record, std::string& out) {
  out.clear();
  BinaryEncoder encoder(out);
  encoder.put(record);
}

template <Structured R>
std::string encode_record(const R& record) {
  std::string out;
  encode_record(record, out);
  return out;
}

template <Structured R>
void decode_record(std::string_view payload, R& record) {
  BinaryDecoder decoder(payload);
  decoder.get(record);
  decoder.expect_end();
}

template <Structured R>
R decode_record(std::string_view payload) {
  R record{};
  decode_record(payload, record);
  return record;
}

}  // namespace explica::formats
