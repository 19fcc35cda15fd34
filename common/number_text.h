#pragma once
// Numbers as text in the shortest form that reads back to the same value (std::to_chars):
// 0.2 is written "0.2", not "0.20000000000000001", and still parses to the same double.

#include <string>

namespace alvinn {

// The shortest decimal text of `v` that parses back to exactly `v` ("800", "0.003",
// "1e+05", "nan", "-inf").
std::string shortest_text(double v);

}  // namespace alvinn
