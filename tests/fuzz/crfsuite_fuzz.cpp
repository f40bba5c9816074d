// Fuzz target: CRFsuite text (crf/crfsuite_text.hpp) -> the reader -> a data set, and when it
// parses and is tiny, a bounded training run (L-BFGS, 3 iterations, one thread) and Viterbi
// tagging of every sequence with the model.  Values such as "a:nan", "a:1e308" or a label
// field that is empty reach the trainer this way.  DataFormatError (file:line) is the expected
// answer to a broken input; std::invalid_argument from the trainer to a data set it refuses.
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "crf/crfsuite_text.hpp"
#include "crf/dataset.hpp"
#include "crf/model.hpp"
#include "crf/trainer.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

constexpr std::size_t kMaxTrainItems = 64;
constexpr std::size_t kMaxTrainAttributes = 256;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace explica::crf;
  try {
    std::istringstream in{std::string(explica::fuzz::as_text(data, size))};
    DatasetBuilder builder;
    std::size_t sequences = 0;
    read_crfsuite_text(in, "data.crfsuite", [&](const std::vector<TextItem>& items) {
      for (const auto& item : items) {
        const auto attributes = item.attributes();
        builder.add_item(attributes, item.label);
      }
      builder.end_sequence("data.crfsuite:" + std::to_string(sequences++));
    });
    const Dataset dataset = builder.finish();
    if (dataset.sequence_count() == 0 || dataset.item_count() > kMaxTrainItems ||
        dataset.attribute_occurrences() > kMaxTrainAttributes)
      return 0;
    TrainerOptions options;
    options.max_iterations = 3;
    options.threads = 1;
    const auto ids = all_sequences(dataset);
    const Model model = train(dataset, ids, options);
    for (std::size_t s = 0; s < dataset.sequence_count(); ++s) {
      const EncodedSequence encoded = model.encode(dataset, s);
      (void)model.tag(encoded);
      (void)model.log_partition(encoded);
    }
  } catch (const DataFormatError&) {
  } catch (const std::invalid_argument&) {
  } catch (const std::exception& e) {
    explica::fuzz::other_exception(e);
  }
  return 0;
}
