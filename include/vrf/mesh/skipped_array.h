#pragma once
/// \file An array a reader passed over because vrf does not read its type (VTK's `Bit` and
/// `String` arrays, a type name vrf does not know): such an array never stops a load. The mesh
/// remembers it, so a load can say so in a note and a scene that asks for it by name gets that
/// reason instead of "no such array".

#include <string>

namespace vrf::mesh {

struct SkippedArray {
  std::string name;
  bool pointData = true;  ///< Point data, else cell data.
  std::string type;       ///< The type as the file names it ("Bit", "String", ...).

  /// "point array 'flags' of type Bit".
  std::string describe() const { return std::string(pointData ? "point" : "cell") + " array '" + name + "' of type " + type; }
};

}  // namespace vrf::mesh
