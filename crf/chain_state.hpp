#pragma once
// Incremental decoding of a growing prefix (FF-EXPD keeps one ChainState per search node).
//
//   ChainState s = start_chain(model);               // empty prefix
//   s = extend(model, s, item_attributes);            // O(L^2) per item; s's old value stays valid
//   s = extend(model, s, item, ChainScores::viterbi); // Viterbi only (decoding, no partition function)
//   std::vector<std::uint32_t> y = viterbi_from(model, s, suffix);   // O(|suffix| L^2 + prefix)
//
// viterbi_from returns labels for the whole prefix + suffix and equals crf::Model::tag on the
// concatenated sequence exactly (same arithmetic, same tie-breaking), because the state keeps
// the Viterbi vector and the backpointers of every prefix item: the prefix's best path may
// change once the suffix is known.  States share their prefix steps (immutable, reference
// counted), so extending a node's state for each child costs one step, not a copy of the
// prefix.  A ChainState is tied to the Model that made it and must not outlive it.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <span>
#include <vector>

#include "crf/model.hpp"

namespace explica::crf {

// An allocator of single objects from a per-thread free list of the blocks of that size freed
// last, so that the next allocation reuses a block still in cache (FF-EXPD's chain steps and
// search-node data: a search frees a breadth-first layer's nodes at once and makes as many
// again).  Blocks are plain ::operator new memory: one freed on another thread joins that
// thread's list; a thread's list holds at most kMaxBlocks and is freed when the thread ends.
namespace detail {
template <std::size_t kSize>
struct RecycledBlocks {
  static constexpr std::size_t kMaxBlocks = std::size_t{1} << 14;
  std::vector<void*> free;
  ~RecycledBlocks() {
    gone() = true;
    for (void* p : free) ::operator delete(p);
  }
  // Trivially destructible, so readable while the thread's other thread_locals are destroyed.
  static bool& gone() {
    thread_local bool flag = false;
    return flag;
  }
  static RecycledBlocks* get() {
    if (gone()) return nullptr;
    thread_local RecycledBlocks blocks;
    return &blocks;
  }
};
}  // namespace detail

template <class T>
struct RecycledAllocator {
  static_assert(alignof(T) <= __STDCPP_DEFAULT_NEW_ALIGNMENT__);
  using value_type = T;
  RecycledAllocator() = default;
  template <class U>
  RecycledAllocator(const RecycledAllocator<U>&) {}
  T* allocate(std::size_t n) {
    if (n == 1)
      if (auto* blocks = detail::RecycledBlocks<sizeof(T)>::get(); blocks && !blocks->free.empty()) {
        void* p = blocks->free.back();
        blocks->free.pop_back();
        return static_cast<T*>(p);
      }
    return static_cast<T*>(::operator new(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) {
    if (n == 1)
      if (auto* blocks = detail::RecycledBlocks<sizeof(T)>::get();
          blocks && blocks->free.size() < detail::RecycledBlocks<sizeof(T)>::kMaxBlocks) {
        blocks->free.push_back(p);
        return;
      }
    ::operator delete(p);
  }
  template <class U>
  bool operator==(const RecycledAllocator<U>&) const { return true; }
};

// What extend computes for the new item: the Viterbi vector and backpointers always (decoding),
// the forward vector only when asked (prefix_log_partition).  FF-EXPD only decodes, and the
// forward pass (L^2 products and L exponentials an item) was a third of its CRF step.
enum class ChainScores { viterbi_and_forward, viterbi };

// One prefix item's decoding state.  Its Viterbi vector and backpointers live in the step itself
// up to kInlineLabels labels (one allocation a step, and the backtrace reads one block a step).
struct ChainStep {
  static constexpr std::uint32_t kInlineLabels = 16;
  explicit ChainStep(std::uint32_t labels);
  ChainStep(const ChainStep&) = delete;
  ChainStep& operator=(const ChainStep&) = delete;

  // Best log score of a prefix path ending in each label.
  std::span<double> viterbi() { return {labels_ <= kInlineLabels ? viterbi_inline_ : viterbi_heap_.get(), labels_}; }
  std::span<const double> viterbi() const { return const_cast<ChainStep*>(this)->viterbi(); }
  // Best previous label, per label (unused for item 0).
  std::span<std::uint32_t> backpointers() {
    return {labels_ <= kInlineLabels ? backpointers_inline_ : backpointers_heap_.get(), labels_};
  }
  std::span<const std::uint32_t> backpointers() const { return const_cast<ChainStep*>(this)->backpointers(); }

  std::shared_ptr<const ChainStep> previous;
  std::vector<double> forward;              // normalised forward vector; empty when extended with ChainScores::viterbi
  double log_forward_scale = 0;             // log of the forward normaliser product: log Z(prefix) = this + log sum(forward * end)
  std::size_t length = 0;                   // items in the prefix including this one

 private:
  std::uint32_t labels_;
  double viterbi_inline_[kInlineLabels];
  std::uint32_t backpointers_inline_[kInlineLabels];
  std::unique_ptr<double[]> viterbi_heap_;  // when labels_ > kInlineLabels
  std::unique_ptr<std::uint32_t[]> backpointers_heap_;
};

class ChainState {
 public:
  ChainState() = default;
  std::size_t length() const { return last_ ? last_->length : 0; }
  bool empty() const { return !last_; }
  // Viterbi vector after the prefix (empty for the empty prefix).
  std::span<const double> viterbi_scores() const;
  // log of the sum over label paths of the prefix's potentials, END transition included, i.e.
  // the prefix's log partition function if it were the whole sequence.  Throws std::logic_error
  // when the state was extended with ChainScores::viterbi.
  double prefix_log_partition(const Model& model) const;
  const std::shared_ptr<const ChainStep>& last() const { return last_; }

 private:
  explicit ChainState(std::shared_ptr<const ChainStep> last) : last_(std::move(last)) {}
  std::shared_ptr<const ChainStep> last_;
  friend ChainState extend_scored(const Model&, const ChainState&, std::span<const double>, ChainScores);
};

ChainState start_chain(const Model& model);
// The state after one more item (attribute ids of the model, e.g. from Model::encode_item).
// ChainScores::viterbi_and_forward after a state extended with ChainScores::viterbi throws
// std::logic_error (the forward vector it would continue is not there).
ChainState extend(const Model& model, const ChainState& state, std::span<const AttributeValue> item,
                  ChainScores scores = ChainScores::viterbi_and_forward);
ChainState extend(const Model& model, const ChainState& state, const EncodedSequence& items);
// The same from the item's state scores (at least label_count() of them, e.g. Model::item_scores
// of the item, or a row the caller summed the same way): extend(model, state, item, scores) is
// extend_scored(model, state, item_scores(item), scores), bit for bit.
ChainState extend_scored(const Model& model, const ChainState& state, std::span<const double> state_scores,
                         ChainScores scores = ChainScores::viterbi_and_forward);
// Best labels of prefix + suffix.
std::vector<std::uint32_t> viterbi_from(const Model& model, const ChainState& state, const EncodedSequence& suffix);
// The same on the suffix's state scores (|suffix| x L, row-major, e.g. rows of Model::item_scores
// cached by the caller), into `labels`; no allocation once `labels` and the thread's scratch
// have grown to the longest suffix.
void viterbi_from(const Model& model, const ChainState& state, std::span<const double> suffix_scores,
                  std::vector<std::uint32_t>& labels);
// The same with the suffix's rows where they are (each L state scores, e.g. a cache's rows),
// without copying them together first.
void viterbi_from(const Model& model, const ChainState& state, std::span<const double* const> suffix_rows,
                  std::vector<std::uint32_t>& labels);

}  // namespace explica::crf
