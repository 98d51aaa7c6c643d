// Helpers shared by the io tests only.
#ifndef CARTOMATIC_SHARED_IO_IO_TEST_UTIL_H_
#define CARTOMATIC_SHARED_IO_IO_TEST_UTIL_H_

#include <fstream>
#include <iterator>
#include <string>

namespace cartomatic::io::testing {

inline void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

inline std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace cartomatic::io::testing

#endif  // CARTOMATIC_SHARED_IO_IO_TEST_UTIL_H_
