#pragma once
// NumPy .npy files of float32 arrays (the format of np.save; the GenDP authors store their
// reference descriptors as sel_feats/<object>.npy this way).
//
// Layout: magic "\x93NUMPY", major, minor version byte; header length (uint16 LE for
// version 1.0, uint32 LE for 2.0 and 3.0); the header, a Python dict literal
//   {'descr': '<f4', 'fortran_order': False, 'shape': (3, 1024), }
// padded with spaces and ended by '\n'; then the data, C order.
//
// The reader is strict: only versions 1.0, 2.0, 3.0; the header must be exactly the three
// keys (any order, optional trailing comma, each once), end with '\n' within the stated
// length, and use ASCII; 'descr' must be '<f4' (little-endian float32; other dtypes,
// big-endian '>f4' included, are rejected by name); 'fortran_order' False; 'shape' a
// tuple of non-negative integers whose product times 4 fits in 64 bits; and the data must be
// exactly that many bytes (fewer: truncated; more: trailing bytes). Every failure is an
// InitError starting with "npy '<name>': " that says what is wrong.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace gendp {

struct NpyArray {
  std::vector<std::int64_t> shape;
  std::vector<float> data;  // C order
};

NpyArray parse_npy_f32(std::span<const std::byte> bytes, const std::string& name);
NpyArray read_npy_f32(const std::string& path);

// Version 1.0 (at most 32 dimensions, NumPy's limit, so the header always fits), padded so
// the data starts at a multiple of 64 bytes, byte for byte what np.save writes.
std::vector<std::byte> encode_npy_f32(std::span<const std::int64_t> shape,
                                      std::span<const float> data);
void write_npy_f32(const std::string& path, std::span<const std::int64_t> shape,
                   std::span<const float> data);

}  // namespace gendp
