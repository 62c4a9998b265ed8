#pragma once
/// \file spelling.h
/// "Did you mean" hints: the one edit distance shared by the scene loader (keys,
/// tables, interpolation names) and the command line (commands, options).

#include <string>
#include <vector>

namespace hamilton {

/// Edit distance with transpositions (optimal string alignment): insertions,
/// deletions, substitutions and swaps of neighbours each count 1
/// ("slrep" → "slerp" is 1, "kitten" → "sitting" 3).
int editDistance(const std::string& a, const std::string& b);

/// The candidate nearest `word` within a distance of max(1, |word| / 3), or "";
/// ties go to the earlier candidate.
std::string nearestName(const std::string& word, const std::vector<std::string>& candidates);

} // namespace hamilton
