#pragma once
// Edit distance and "did you mean" suggestions for error messages.

#include <string>
#include <vector>

namespace rir {

// Levenshtein distance (insert, delete, substitute a character; each 1).
int EditDistance(const std::string& a, const std::string& b);

// The candidate closest to `word` by case-insensitive edit distance, or ""
// when there is none within max(2, word.size() / 3) edits (a suggestion
// further away would mislead more than help). Ties go to the first.
std::string ClosestName(const std::string& word,
                        const std::vector<std::string>& candidates);

// "a, b, c" (or "none" when empty).
std::string JoinNames(const std::vector<std::string>& names);

}  // namespace rir
