#include "crf/crfsuite_text.hpp"

#include <charconv>
#include <cmath>
#include <fmt/core.h>
#include <fstream>
#include <memory>

#include "formats/bounded_text.hpp"
#include "formats/text_file.hpp"

namespace explica::crf {

std::vector<NamedAttribute> TextItem::attributes() const {
  std::vector<NamedAttribute> out;
  out.reserve(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) out.push_back({names[i], values[i]});
  return out;
}

namespace {

void parse_field(std::string_view field, TextItem& item, const std::string& source, std::size_t line) {
  // Find the last ':' that is not escaped.
  std::size_t colon = std::string_view::npos;
  for (std::size_t i = 0; i < field.size(); ++i) {
    if (field[i] == '\\') ++i;
    else if (field[i] == ':') colon = i;
  }
  std::string name;
  const std::string_view raw = field.substr(0, colon);
  name.reserve(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] == '\\' && i + 1 < raw.size()) ++i;
    name.push_back(raw[i]);
  }
  if (name.empty())
    throw DataFormatError(fmt::format("{}:{}: attribute field '{}' has an empty name", source, line, field));
  double value = 1.0;
  if (colon != std::string_view::npos) {
    const std::string_view text = field.substr(colon + 1);
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || ptr != text.data() + text.size() || text.empty())
      throw DataFormatError(fmt::format("{}:{}: attribute '{}' has a value that is not a number: '{}'", source, line,
                                        name, text));
    if (!std::isfinite(value))
      throw DataFormatError(fmt::format("{}:{}: attribute '{}' has the value '{}': values must be finite numbers",
                                        source, line, name, text));
  }
  item.names.push_back(std::move(name));
  item.values.push_back(value);
}

}  // namespace

void read_crfsuite_text(std::istream& in, const std::string& source_name,
                        const std::function<void(const std::vector<TextItem>&)>& on_sequence, CrfsuiteTextRules rules) {
  std::vector<TextItem> sequence;
  std::string line;
  std::size_t line_number = 0;
  for (;;) {
    const formats::LineRead got = formats::read_bounded_line(in, line, kMaxCrfsuiteLineBytes);
    if (got == formats::LineRead::end) break;
    ++line_number;
    if (got == formats::LineRead::too_long)
      throw DataFormatError(fmt::format("{}:{}: line longer than {} MiB", source_name, line_number,
                                        kMaxCrfsuiteLineBytes >> 20));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty() && line.find_first_not_of(" \t\r\v\f") == std::string::npos)
      throw DataFormatError(fmt::format("{}:{}: the line holds only spaces or tabs (a line between sequences must "
                                        "be empty; an item line starts with its label)",
                                        source_name, line_number));
    if (line.empty()) {
      if (!sequence.empty()) on_sequence(sequence);
      sequence.clear();
      continue;
    }
    TextItem item;
    std::size_t start = 0;
    bool first = true;
    while (start <= line.size()) {
      auto tab = line.find('\t', start);
      if (tab == std::string::npos) tab = line.size();
      const std::string_view field(line.data() + start, tab - start);
      if (first) {
        item.label = std::string(field);
        if (rules.labels_required && field.find_first_not_of(" \v\f") == std::string_view::npos)
          throw DataFormatError(fmt::format("{}:{}: the item has an empty label (training data needs a label "
                                            "before the first tab)",
                                            source_name, line_number));
      } else if (!field.empty()) {
        parse_field(field, item, source_name, line_number);
      }
      first = false;
      start = tab + 1;
    }
    sequence.push_back(std::move(item));
  }
  if (in.bad()) throw DataFormatError(source_name + ": read error");
  if (!sequence.empty()) on_sequence(sequence);
}

void read_crfsuite_file(const std::filesystem::path& path,
                        const std::function<void(const std::vector<TextItem>&)>& on_sequence, CrfsuiteTextRules rules) {
  std::unique_ptr<formats::InputFile> file;
  try {
    file = std::make_unique<formats::InputFile>(path.string(), "CRFsuite data file");
  } catch (const formats::TextFileError& e) {  // "FILE: reason"
    throw DataFormatError(e.what());
  }
  read_crfsuite_text(file->stream(), path.string(), on_sequence, rules);
}

void add_crfsuite_file(DatasetBuilder& builder, const std::filesystem::path& path) {
  std::size_t n = 0;
  const std::string stem = path.filename().string();
  read_crfsuite_file(
      path,
      [&](const std::vector<TextItem>& items) {
        for (const auto& item : items) {
          const auto attributes = item.attributes();
          builder.add_item(attributes, item.label);
        }
        builder.end_sequence(fmt::format("{}:{}", stem, n++));
      },
      CrfsuiteTextRules{.labels_required = true});
  if (n == 0)
    throw DataFormatError(path.string() + ": holds no sequences (training data is item lines LABEL<TAB>attribute..., "
                                          "a blank line between sequences)");
}

std::string format_crfsuite_item(const std::string& label, const std::vector<NamedAttribute>& attributes) {
  std::string out = label;
  for (const auto& a : attributes) {
    out += '\t';
    for (const char c : a.name) {
      if (c == ':' || c == '\\') out += '\\';
      out += c;
    }
    if (a.value != 1.0) out += fmt::format(":{}", a.value);
  }
  return out;
}

}  // namespace explica::crf
