// CoNLL-2000 files as CRF items (see conll2000_chunking.hpp).
#include "pipelines/commands/conll2000_chunking.hpp"

#include <memory>
#include <sstream>

#include "formats/bounded_text.hpp"
#include "formats/text_file.hpp"

namespace explica::cli {

using crf::DataFormatError;
using crf::DatasetBuilder;

void read_conll2000(const std::filesystem::path& path,
                    const std::function<void(const std::vector<ConllToken>&)>& on_sentence) {
  std::unique_ptr<formats::InputFile> file;
  try {
    file = std::make_unique<formats::InputFile>(path.string(), "CoNLL-2000 file");
  } catch (const formats::TextFileError& e) {  // "FILE: reason"
    throw DataFormatError(e.what());
  }
  std::istream& in = file->stream();
  std::vector<ConllToken> sentence;
  std::string line;
  std::size_t line_number = 0;
  // Lines bounded as CRFsuite text's are (4 MiB): a CoNLL line is one token.
  constexpr std::size_t kMaxLineBytes = std::size_t{4} << 20;
  for (formats::LineRead r; (r = formats::read_bounded_line(in, line, kMaxLineBytes)) != formats::LineRead::end;) {
    ++line_number;
    if (r == formats::LineRead::too_long)
      throw DataFormatError(path.string() + ":" + std::to_string(line_number) + ": line longer than 4 MiB");
    if (line.empty()) {
      if (!sentence.empty()) on_sentence(sentence);
      sentence.clear();
      continue;
    }
    std::istringstream fields(line);
    ConllToken t;
    if (!(fields >> t.word >> t.pos >> t.chunk))
      throw DataFormatError(path.string() + ":" + std::to_string(line_number) + ": expected 'word POS chunk'");
    sentence.push_back(std::move(t));
  }
  if (!sentence.empty()) on_sentence(sentence);
}

std::vector<TextItem> conll2000_items(const std::vector<ConllToken>& s) {
  const int n = static_cast<int>(s.size());
  std::vector<TextItem> items(s.size());
  auto word = [&](int i) -> const std::string& { return s[static_cast<std::size_t>(i)].word; };
  auto pos = [&](int i) -> const std::string& { return s[static_cast<std::size_t>(i)].pos; };
  for (int t = 0; t < n; ++t) {
    TextItem& item = items[static_cast<std::size_t>(t)];
    item.label = s[static_cast<std::size_t>(t)].chunk;
    auto add = [&](std::string name) {
      item.names.push_back(std::move(name));
      item.values.push_back(1.0);
    };
    auto in = [&](int i) { return i >= 0 && i < n; };
    for (int d = -2; d <= 2; ++d)
      if (in(t + d)) add("w[" + std::to_string(d) + "]=" + word(t + d));
    if (in(t - 1)) add("w[-1]|w[0]=" + word(t - 1) + "|" + word(t));
    if (in(t + 1)) add("w[0]|w[1]=" + word(t) + "|" + word(t + 1));
    for (int d = -2; d <= 2; ++d)
      if (in(t + d)) add("pos[" + std::to_string(d) + "]=" + pos(t + d));
    for (int d = -2; d <= 1; ++d)
      if (in(t + d) && in(t + d + 1))
        add("pos[" + std::to_string(d) + "]|pos[" + std::to_string(d + 1) + "]=" + pos(t + d) + "|" + pos(t + d + 1));
    for (int d = -2; d <= 0; ++d)
      if (in(t + d) && in(t + d + 2))
        add("pos[" + std::to_string(d) + "]|pos[" + std::to_string(d + 1) + "]|pos[" + std::to_string(d + 2) +
            "]=" + pos(t + d) + "|" + pos(t + d + 1) + "|" + pos(t + d + 2));
    if (t == 0) add("__BOS__");
    if (t == n - 1) add("__EOS__");
  }
  return items;
}

Dataset read_conll2000_dataset(const std::filesystem::path& path, std::size_t max_sentences) {
  DatasetBuilder builder;
  std::size_t count = 0;
  read_conll2000(path, [&](const std::vector<ConllToken>& sentence) {
    if (max_sentences > 0 && count >= max_sentences) return;
    for (const auto& item : conll2000_items(sentence)) {
      const auto attributes = item.attributes();
      builder.add_item(attributes, item.label);
    }
    builder.end_sequence();
    ++count;
  });
  return builder.finish();
}

}  // namespace explica::cli
