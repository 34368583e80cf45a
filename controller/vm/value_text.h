// KRL value text -> cells, for writes from outside the program (DDS commands, HotEdit, host
// functions): `5`, `2.5`, `TRUE`, `#VAR`, `"text"`, `{X 1,Y 2,Z 3,A 0,B 90,C 0}`,
// `{E6POS: X 1, S 6}`, nested aggregates. Components an aggregate does not name keep their
// value (like the manual's geometric aggregates). The whole text is parsed before anything is
// written, so malformed input changes nothing.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace krcell::krl {
struct Type;
}

namespace krcell::vm {

/// One cell to assign: offset from the variable's first cell and its bits.
struct CellWrite {
  std::uint32_t offset = 0;
  std::uint32_t bits = 0;
  bool valid = true;  ///< false: the cell becomes invalid (rest of a shorter string)
};

/// Parses `text` as a value of `type` into cell writes. False with `error` set (nothing to
/// write) when the text is not a value of that type.
bool parse_value_text(std::string_view text, const krl::Type* type, std::vector<CellWrite>& out,
                      std::string& error);

}  // namespace krcell::vm
