#pragma once
// CRFsuite's text data format, for training and tagging:
//   LABEL<TAB>attribute[:value]<TAB>attribute[:value]...     one item a line
//   (blank line)                                              between sequences
// A value follows the last unescaped ':'; inside names "\:" is ':' and "\\" is '\' (CRFsuite's
// escaping).  A missing value is 1.  The label field may be empty when tagging.
//
// Refused with file:line: a line of only spaces or tabs (it looks blank but does not end the
// sequence), an attribute with an empty name (":2"), a value that is not a finite number
// ("x:nan", "x:inf", "x:1e999", "x:abc", "x:"), lines longer than 4 MiB; and for training (add_crfsuite_file)
// an empty label and a file without any sequence.  Empty fields (two tabs) are skipped, as
// CRFsuite does.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

#include "crf/dataset.hpp"

namespace explica::crf {

class DataFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TextItem {
  std::string label;
  std::vector<std::string> names;
  std::vector<double> values;
  // The item's attributes as views into names (valid while the item lives).
  std::vector<NamedAttribute> attributes() const;
};

inline constexpr std::size_t kMaxCrfsuiteLineBytes = 4u << 20;

struct CrfsuiteTextRules {
  bool labels_required = false;  // training: every item needs a label
};

// Calls on_sequence for every sequence, in file order.  Throws DataFormatError naming
// `source_name` and the line.
void read_crfsuite_text(std::istream& in, const std::string& source_name,
                        const std::function<void(const std::vector<TextItem>&)>& on_sequence,
                        CrfsuiteTextRules rules = {});
void read_crfsuite_file(const std::filesystem::path& path,
                        const std::function<void(const std::vector<TextItem>&)>& on_sequence,
                        CrfsuiteTextRules rules = {});

// Adds every sequence of the file to a builder (sequence ids "<file>:<n>", each its own group);
// labels are required and a file without sequences is an error.
void add_crfsuite_file(DatasetBuilder& builder, const std::filesystem::path& path);

// One item line in the format (escaping names).
std::string format_crfsuite_item(const std::string& label, const std::vector<NamedAttribute>& attributes);

}  // namespace explica::crf
