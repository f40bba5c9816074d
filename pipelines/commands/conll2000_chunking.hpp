#pragma once
// CoNLL-2000 chunking data (`word POS chunk` lines) turned into CRF items with the 19 standard
// attribute templates of the CoNLL-2000 chunking task (the ones CRFsuite's example
// uses): w[-2..2], w[-1]|w[0], w[0]|w[1], pos[-2..2], the POS bigrams and trigrams, plus
// __BOS__ / __EOS__ on the first / last token.  Used by `explica crf conll2000` and the CRF
// benchmark (tests/bench/crf_bench.cpp), so that every figure comes from the same features.
// A data loader for one corpus, so it lives beside its command, not in the CRF library.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "crf/crfsuite_text.hpp"
#include "crf/dataset.hpp"

namespace explica::cli {

using crf::Dataset;
using crf::TextItem;

struct ConllToken {
  std::string word, pos, chunk;
};

// Calls on_sentence for every sentence of a CoNLL-2000 file.
void read_conll2000(const std::filesystem::path& path,
                    const std::function<void(const std::vector<ConllToken>&)>& on_sentence);
// The attributes of every token of a sentence, label = chunk tag.
std::vector<TextItem> conll2000_items(const std::vector<ConllToken>& sentence);
// All sentences of a file as a data set; `max_sentences` > 0 keeps only the first ones.
Dataset read_conll2000_dataset(const std::filesystem::path& path, std::size_t max_sentences = 0);

}  // namespace explica::cli
