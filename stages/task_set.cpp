// The task set of a domain from its tasks text or the defaults (task_set.hpp has the format).
#include "stages/task_set.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include "stages/blocks/blocks_world.hpp"
#include "stages/rover/rover_labeler.hpp"
#include "stages/rover/rover_layout.hpp"

namespace explica::stages {
namespace {

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return "";
  const auto last = text.find_last_not_of(" \t\r");
  return std::string(text.substr(first, last - first + 1));
}

std::vector<std::string> words(std::string_view text) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '(' || text[i] == ')')) ++i;
    const std::size_t start = i;
    while (i < text.size() && !(text[i] == ' ' || text[i] == '\t' || text[i] == '(' || text[i] == ')')) ++i;
    if (i > start) out.emplace_back(text.substr(start, i - start));
  }
  return out;
}

bool has_attribute(const formats::Problem& problem, std::string_view key) {
  return std::any_of(problem.attributes.begin(), problem.attributes.end(),
                     [&](const formats::KeyValue& kv) { return kv.key == key; });
}

void check_task_name(const std::string& name, const std::string& where) {
  if (name.empty() || name == "-" || name == "START" || name.find_first_of("+>|, \t") != std::string::npos)
    throw std::invalid_argument(where + ": task name '" + name +
                                "' is empty, '-', 'START' or contains '+', '>', '|', ',' or a space");
}

bool is_template(const std::string& name) { return name.find('$') != std::string::npos; }

// Every $k of a template name is $1..$9: `$0` (arguments count from 1) and a bare '$' are errors.
void check_template_name(const std::string& name, const std::string& where) {
  for (std::size_t i = 0; i < name.size(); ++i) {
    if (name[i] != '$') continue;
    if (i + 1 < name.size() && name[i + 1] == '0')
      throw std::invalid_argument(where + ": task name '" + name + "': $0 names no argument ($1 is the atom's first)");
    if (i + 1 >= name.size() || name[i + 1] < '1' || name[i + 1] > '9')
      throw std::invalid_argument(where + ": task name '" + name + "': '$' must be followed by an argument number 1-9");
  }
}

// The largest $k of a template name (0 for none).
std::size_t largest_argument(const std::string& name) {
  std::size_t k = 0;
  for (std::size_t i = 0; i + 1 < name.size(); ++i)
    if (name[i] == '$' && name[i + 1] >= '1' && name[i + 1] <= '9') k = std::max<std::size_t>(k, name[i + 1] - '0');
  return k;
}

// Whether pattern `p` matches the atom split into predicate and arguments.
bool matches(const TaskPattern& p, const std::vector<std::string>& parts) {
  if (parts.empty() || (p.predicate != "*" && p.predicate != parts[0])) return false;
  if (p.args.size() > parts.size() - 1) return false;
  for (std::size_t k = 0; k < p.args.size(); ++k)
    if (p.args[k] != "*" && p.args[k][0] != '?' && p.args[k] != parts[k + 1]) return false;
  return true;
}

// NAME-$1 with the atom's arguments (parts[1..]) in upper case; "" when $k is past the atom's end.
std::string instantiate(const std::string& name, const std::vector<std::string>& parts) {
  std::string out;
  for (std::size_t i = 0; i < name.size(); ++i) {
    if (name[i] == '$' && i + 1 < name.size() && name[i + 1] >= '1' && name[i + 1] <= '9') {
      const std::size_t k = static_cast<std::size_t>(name[i + 1] - '0');
      if (k >= parts.size()) return "";
      for (char c : parts[k]) out += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      ++i;
    } else {
      out += name[i];
    }
  }
  return out;
}

}  // namespace

std::string TaskSet::task_name_of_atom(std::string_view atom) const {
  const auto parts = words(lower(atom));
  if (parts.empty()) return "";
  for (const auto& p : patterns)
    if (matches(p, parts)) return is_template(p.task) ? instantiate(p.task, parts) : p.task;
  return "";
}

std::size_t TaskSet::task_of_atom(std::string_view atom) const {
  const std::string name = task_name_of_atom(atom);
  if (name.empty()) return npos;
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? npos : static_cast<std::size_t>(it - names.begin());
}

void TaskSet::resolve(const std::vector<std::string>& public_goal) {
  if (templates.empty()) return;
  // Declaration order: walk the lines' tasks again, a template replaced by its instances.
  std::vector<std::string> ordered;
  for (const auto& t : order_) {
    if (!is_template(t)) {
      if (std::find(ordered.begin(), ordered.end(), t) == ordered.end()) ordered.push_back(t);
      continue;
    }
    for (const auto& atom : public_goal) {
      const auto parts = words(lower(atom));
      // The atom is this template's when the first pattern matching it is one of its lines.
      const auto first = std::find_if(patterns.begin(), patterns.end(),
                                      [&](const TaskPattern& p) { return matches(p, parts); });
      if (first == patterns.end() || first->task != t) continue;
      const std::string name = instantiate(t, parts);
      if (!name.empty() && std::find(ordered.begin(), ordered.end(), name) == ordered.end()) ordered.push_back(name);
    }
  }
  names = std::move(ordered);
  templates.clear();
}

bool TaskSet::contains(std::string_view task) const { return std::find(names.begin(), names.end(), task) != names.end(); }

TaskSet parse_task_set(std::string_view text, const std::string& source) {
  TaskSet set;
  set.declared = true;
  set.source = source;
  std::size_t line_number = 0, start = 0;
  bool labels_given = false;
  while (start <= text.size()) {
    const auto end = text.find('\n', start);
    std::string line(text.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    ++line_number;
    start = end == std::string_view::npos ? text.size() + 1 : end + 1;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    line = trim(line);
    if (line.empty()) continue;
    const std::string where = source + ":" + std::to_string(line_number);
    if (line.rfind("labels:", 0) == 0) {
      const std::string value = trim(line.substr(7));
      if (labels_given) throw std::invalid_argument(where + ": 'labels:' given twice");
      labels_given = true;
      if (value == "sets") set.sets = true;
      else if (value != "single") throw std::invalid_argument(where + ": labels: single or sets, not '" + value + "'");
      continue;
    }
    if (line.rfind("task", 0) != 0 || (line.size() > 4 && line[4] != ' ' && line[4] != '\t'))
      throw std::invalid_argument(where + ": expected 'task NAME: PREDICATE [ARG ...]' or 'labels: single|sets', got '" +
                                  line + "'");
    const std::string rest = trim(line.substr(4));
    const auto colon = rest.find(':');
    const std::string name = trim(rest.substr(0, colon));
    if (name.empty()) throw std::invalid_argument(where + ": a task line needs a NAME ('task NAME: PREDICATE [ARG ...]')");
    check_template_name(name, where);
    check_task_name(is_template(name) ? instantiate(name, {"", "X", "X", "X", "X", "X", "X", "X", "X", "X"}) : name,
                    where);
    if (is_template(name)) {
      if (colon == std::string::npos) throw std::invalid_argument(where + ": template task " + name + " needs a pattern");
      if (std::find(set.templates.begin(), set.templates.end(), name) == set.templates.end())
        set.templates.push_back(name);
    } else if (!set.contains(name)) {
      set.names.push_back(name);
    }
    if (std::find(set.order_.begin(), set.order_.end(), name) == set.order_.end()) set.order_.push_back(name);
    if (colon == std::string::npos) continue;
    const auto pattern = words(lower(rest.substr(colon + 1)));
    if (pattern.empty()) throw std::invalid_argument(where + ": task " + name + ": a predicate must follow ':'");
    set.patterns.push_back({name, pattern[0], {pattern.begin() + 1, pattern.end()}, line_number});
  }
  if (set.names.empty() && set.templates.empty()) throw std::invalid_argument(source + ": declares no task");
  return set;
}

void check_task_set(const TaskSet& tasks, const planner::Domain& domain) {
  std::size_t widest = 0;
  std::string names;
  for (const auto& p : domain.predicates) {
    widest = std::max(widest, p.parameter_types.size());
    names += (names.empty() ? "" : ", ") + p.name + "/" + std::to_string(p.parameter_types.size());
  }
  for (const auto& p : tasks.patterns) {
    const std::string where = tasks.source + ":" + std::to_string(p.line);
    std::size_t arity = widest;
    std::string what = "the widest predicate of domain '" + domain.name + "' takes";
    if (p.predicate != "*") {
      const planner::PredicateSignature* signature = domain.find_predicate(p.predicate);
      if (!signature)
        throw std::invalid_argument(where + ": task " + p.task + ": predicate '" + p.predicate + "' is not one of domain '" +
                                    domain.name + "' (" + names + ")");
      arity = signature->parameter_types.size();
      what = p.predicate + " takes";
      if (p.args.size() > arity)
        throw std::invalid_argument(where + ": task " + p.task + ": " + p.predicate + " takes " + std::to_string(arity) +
                                    " argument(s) in domain '" + domain.name + "', the pattern gives " +
                                    std::to_string(p.args.size()));
    }
    if (const std::size_t k = largest_argument(p.task); k > arity)
      throw std::invalid_argument(where + ": task " + p.task + ": $" + std::to_string(k) + " is past the atom's end: " +
                                  what + " " + std::to_string(arity) + " argument(s)");
  }
}

TaskSet parse_task_names(std::string_view list, const std::string& source) {
  TaskSet set;
  set.declared = true;
  std::size_t start = 0;
  while (start <= list.size()) {
    const auto comma = list.find(',', start);
    const std::string name =
        trim(std::string(list.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    start = comma == std::string_view::npos ? list.size() + 1 : comma + 1;
    check_task_name(name, source);
    if (!set.contains(name)) set.names.push_back(name);
  }
  return set;
}

TaskSet task_set_of(const formats::Problem& problem) {
  for (const auto& kv : problem.attributes)
    if (kv.key == kTasksAttribute) {
      TaskSet set = parse_task_set(kv.value, "problem '" + problem.problem_id + "' attribute tasks");
      set.resolve(problem.public_goal);
      return set;
    }
  TaskSet set;
  if (has_attribute(problem, rover::kLayoutAttribute)) {
    set.names = rover::rover_tasks();
    return set;
  }
  if (has_attribute(problem, blocks::kLayoutAttribute)) {
    set.names = {std::string(blocks::kBuildTower)};
    return set;
  }
  // One task per goal predicate, in order of first appearance in the public goal.
  for (const auto& atom : problem.public_goal) {
    const auto parts = words(lower(atom));
    if (parts.empty()) continue;
    std::string name;
    for (char c : parts[0]) name += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (!set.contains(name)) {
      set.names.push_back(name);
      set.patterns.push_back({name, parts[0], {}});
    }
  }
  return set;
}

void attach_task_set(formats::Problem& problem, const std::string& text, const std::string& source) {
  parse_task_set(text, source);  // throws on a bad text
  for (auto& kv : problem.attributes)
    if (kv.key == kTasksAttribute) {
      kv.value = text;
      return;
    }
  problem.attributes.push_back({std::string(kTasksAttribute), text});
}

}  // namespace explica::stages
