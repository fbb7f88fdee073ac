#include "scheduler/solvers.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>

#include "core/enum_names.h"
#include "scheduler/milp.h"

namespace qocsim::scheduler {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// UL slots from s0 to sU inclusive.
std::vector<int> UlWindow(const network::SlotGrid& g, int s0, int su) {
  std::vector<int> w;
  for (int j : g.ul_slots()) {
    if (j >= s0 && j <= su) w.push_back(j);
  }
  return w;
}

std::vector<int> DlAfter(const network::SlotGrid& g, int su) {
  std::vector<int> w;
  for (int j : g.dl_slots()) {
    if (j > su) w.push_back(j);
  }
  return w;
}

// Fills UL PRBs in slot order from s0 (split) or first-fit by decreasing need into whole slots
// (no split). Returns per-robot allocations, or nullopt if they do not fit in `window`.
std::optional<std::vector<std::vector<Allocation>>> FillUplink(const SlotProblem& p,
                                                               const std::vector<int>& window) {
  const int n = static_cast<int>(p.robots.size());
  std::vector<std::vector<Allocation>> out(n);
  if (p.allow_split) {
    std::size_t k = 0;
    int left = window.empty() ? 0 : p.capacity;
    for (int i = 0; i < n; ++i) {
      int need = p.robots[i].ul_prbs;
      while (need > 0) {
        if (k >= window.size()) return std::nullopt;
        const int take = std::min(need, left);
        if (take > 0) out[i].push_back({window[k], take});
        need -= take;
        left -= take;
        if (left == 0) ++k, left = p.capacity;
      }
    }
    return out;
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return p.robots[a].ul_prbs > p.robots[b].ul_prbs; });
  std::vector<int> free(window.size(), p.capacity);
  for (int i : order) {
    const int need = p.robots[i].ul_prbs;
    auto it = std::find_if(free.begin(), free.end(), [need](int f) { return f >= need; });
    if (it == free.end()) return std::nullopt;
    *it -= need;
    out[i].push_back({window[it - free.begin()], need});
  }
  return out;
}

// An uplink choice: first and last UL slot, both used, and every robot's UL PRBs between them.
struct UplinkChoice {
  int s0, su;
  std::vector<std::vector<Allocation>> ul;
};

// UL allocations in the window [s0, sU] that use both ends: one robot (or, when splitting, one
// PRB) is placed in sU first, the rest fills the window from s0 on.
std::optional<UplinkChoice> ChooseUplink(const SlotProblem& p, int s0, int su) {
  const std::vector<int> window = UlWindow(p.grid, s0, su);
  if (s0 == su) {
    auto ul = FillUplink(p, window);
    if (!ul) return std::nullopt;
    return UplinkChoice{s0, su, std::move(*ul)};
  }
  // Reserve the end: the smallest need goes to sU whole (or 1 PRB of it when splitting).
  const int n = static_cast<int>(p.robots.size());
  int anchor = 0;
  for (int i = 1; i < n; ++i) {
    if (p.robots[i].ul_prbs < p.robots[anchor].ul_prbs) anchor = i;
  }
  const int reserved = p.allow_split ? 1 : p.robots[anchor].ul_prbs;
  if (reserved == p.robots[anchor].ul_prbs && n == 1) return std::nullopt;  // cannot use both ends
  SlotProblem rest = p;
  rest.robots[anchor].ul_prbs -= reserved;
  // Fill the others (and the anchor's remainder) from s0, with sU's capacity reduced.
  std::vector<std::vector<Allocation>> ul(n);
  std::vector<int> free(window.size(), p.capacity);
  free.back() -= reserved;
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (!p.allow_split) {
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return rest.robots[a].ul_prbs > rest.robots[b].ul_prbs; });
  }
  std::size_t k = 0;
  for (int i : order) {
    int need = rest.robots[i].ul_prbs;
    if (need == 0) continue;
    if (p.allow_split) {
      while (need > 0) {
        while (k < window.size() && free[k] == 0) ++k;
        if (k >= window.size()) return std::nullopt;
        const int take = std::min(need, free[k]);
        ul[i].push_back({window[k], take});
        free[k] -= take;
        need -= take;
      }
    } else {
      auto it = std::find_if(free.begin(), free.end(), [need](int f) { return f >= need; });
      if (it == free.end()) return std::nullopt;
      *it -= need;
      ul[i].push_back({window[it - free.begin()], need});
    }
  }
  // The anchor's reserved PRBs in sU, merged into its allocation list in slot order.
  auto& mine = ul[anchor];
  if (!mine.empty() && mine.back().slot == su) {
    mine.back().prbs += reserved;
  } else {
    mine.push_back({su, reserved});
  }
  std::sort(mine.begin(), mine.end(),
            [](const Allocation& a, const Allocation& b) { return a.slot < b.slot; });
  if (free.front() == p.capacity) return std::nullopt;  // s0 unused
  return UplinkChoice{s0, su, std::move(ul)};
}

// Whether the smallest feasible sU is always best: a later sU keeps every e2e and only shortens
// allocation delays and removes DL slots, which never helps when the scheme's value is
// non-decreasing in the allocation delay (always for schemes 2 and 3 and the e2e rule; for
// schemes 1 and 4 when the table is monotone in d_alloc). Otherwise every sU is tried.
bool SmallestLastUlDominates(const SlotProblem& p) {
  if (p.scheme == Scheme::kMinDelay || p.scheme == Scheme::kMaxDelay) return true;
  if (p.qoc.rule() == ReliabilityRule::kE2e) return true;
  std::map<int, double> previous;  // e2e -> value at the last alloc seen (entries are sorted)
  for (const auto& [key, entry] : p.qoc.entries()) {
    const double v = p.scheme == Scheme::kMaxQoc ? entry.q : (entry.q > 0.0 ? 1.0 : 0.0);
    auto it = previous.find(key.first);
    if (it != previous.end() && v < it->second) return false;
    previous[key.first] = v;
  }
  return true;
}

// The uplink choices worth solving for one s0, smallest sU first.
std::vector<UplinkChoice> UplinkChoices(const SlotProblem& p, int s0, bool smallest_only) {
  std::vector<UplinkChoice> out;
  for (int su : p.grid.ul_slots()) {
    if (su < s0) continue;
    auto up = ChooseUplink(p, s0, su);
    if (!up) continue;
    out.push_back(std::move(*up));
    if (smallest_only) break;
  }
  return out;
}

// DL PRBs for robots with given [first, last] DL slots: one PRB at each end is fixed, the rest
// goes earliest-deadline-first into the slots' remaining capacity (optimal for splittable
// demands with windows). nullopt if it does not fit.
std::optional<std::vector<std::vector<Allocation>>> FillDownlink(
    const SlotProblem& p, const std::vector<std::pair<int, int>>& interval) {
  const int n = static_cast<int>(p.robots.size());
  std::map<int, int> free;
  for (int j : p.grid.dl_slots()) free[j] = p.capacity;
  std::vector<std::map<int, int>> got(n);
  std::vector<int> rest(n);
  for (int i = 0; i < n; ++i) {
    const auto [f, l] = interval[i];
    const int need = p.robots[i].dl_prbs;
    if (f == l) {
      got[i][f] += need;
      free[f] -= need;
      rest[i] = 0;
    } else {
      got[i][f] += 1;
      got[i][l] += 1;
      free[f] -= 1;
      free[l] -= 1;
      rest[i] = need - 2;
    }
  }
  for (const auto& [slot, left] : free) {
    if (left < 0) return std::nullopt;
  }
  for (auto& [slot, left] : free) {
    std::vector<int> active;
    for (int i = 0; i < n; ++i) {
      if (rest[i] > 0 && interval[i].first <= slot && slot <= interval[i].second)
        active.push_back(i);
    }
    std::stable_sort(active.begin(), active.end(),
                     [&](int a, int b) { return interval[a].second < interval[b].second; });
    for (int i : active) {
      const int take = std::min(rest[i], left);
      if (take > 0) got[i][slot] += take;
      rest[i] -= take;
      left -= take;
    }
  }
  std::vector<std::vector<Allocation>> out(n);
  for (int i = 0; i < n; ++i) {
    if (rest[i] > 0) return std::nullopt;
    for (const auto& [slot, prbs] : got[i]) out[i].push_back({slot, prbs});
  }
  return out;
}

SlotPlan Infeasible(const SlotProblem& p, const std::string& solver) {
  SlotPlan plan;
  plan.solver = solver;
  plan.status = PlanStatus::kInfeasible;
  long long ul = 0, dl = 0;
  for (const auto& r : p.robots) ul += r.ul_prbs, dl += r.dl_prbs;
  const long long ul_cap = static_cast<long long>(p.capacity) * p.grid.ul_slots().size();
  const long long dl_cap = static_cast<long long>(p.capacity) * p.grid.dl_slots().size();
  if (ul > ul_cap) {
    plan.reason = fmt::format("uplink: the robots need {} PRBs, the period's {} UL slots carry {}",
                              ul, p.grid.ul_slots().size(), ul_cap);
  } else if (dl > dl_cap) {
    plan.reason =
        fmt::format("downlink: the robots need {} PRBs, the period's {} DL slots carry {}", dl,
                    p.grid.dl_slots().size(), dl_cap);
  } else {
    plan.reason = fmt::format(
        "no first/last UL slot pair leaves enough DL capacity after the uplink for {} robots "
        "({} UL and {} DL PRBs){}",
        p.robots.size(), ul, dl,
        p.scheme == Scheme::kMinDelayStable ? ", with every robot at a delay of Q > 0" : "");
  }
  return plan;
}

bool Better(const SlotProblem& p, double a, double b) {
  return Maximises(p.scheme) ? a > b + 1e-12 : a < b - 1e-12;
}

core::Result<SlotPlan> Finish(const SlotProblem& p, SlotPlan plan, Clock::time_point start) {
  QOCSIM_TRY(Evaluate(p, plan));
  plan.solve_ms = MsSince(start);
  QOCSIM_TRY(CheckPlan(p, plan));
  return plan;
}

// Greedy, scheme 2: for each s0, DL PRBs in time order, smallest demand first.
core::Result<SlotPlan> SolveGreedy(const SlotProblem& p) {
  const auto start = Clock::now();
  const int n = static_cast<int>(p.robots.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return p.robots[a].dl_prbs < p.robots[b].dl_prbs; });
  std::optional<SlotPlan> best;
  for (int s0 : p.grid.ul_slots()) {
    auto ups = UplinkChoices(p, s0, true);
    if (ups.empty()) continue;
    const UplinkChoice* up = &ups.front();
    const std::vector<int> dl = DlAfter(p.grid, up->su);
    std::vector<std::vector<Allocation>> down(n);
    std::size_t k = 0;
    int left = p.capacity;
    bool fits = true;
    for (int i : order) {
      int need = p.robots[i].dl_prbs;
      if (!p.allow_split && need > left) ++k, left = p.capacity;  // whole packet in one slot
      while (need > 0 && fits) {
        if (k >= dl.size()) {
          fits = false;
          break;
        }
        const int take = std::min(need, left);
        down[i].push_back({dl[k], take});
        need -= take;
        left -= take;
        if (left == 0) ++k, left = p.capacity;
      }
      if (!fits) break;
    }
    if (!fits) continue;
    SlotPlan plan;
    plan.robots.resize(n);
    for (int i = 0; i < n; ++i) plan.robots[i].ul = up->ul[i], plan.robots[i].dl = down[i];
    QOCSIM_TRY(Evaluate(p, plan));
    if (!best || Better(p, plan.objective, best->objective)) best = std::move(plan);
  }
  if (!best) return Infeasible(p, "greedy");
  best->solver = "greedy";
  best->status = PlanStatus::kOptimal;
  return Finish(p, std::move(*best), start);
}

// Class ILP for one uplink choice: counts of robots per (class, first DL, last DL).
struct ClassResult {
  double objective;
  std::vector<std::pair<int, int>> interval;  // per robot, slot ids
  Milp::Solution::Status status;
  double gap;
};

std::optional<ClassResult> SolveClassesFor(const SlotProblem& p, const UplinkChoice& up,
                                           double time_limit_s) {
  const std::vector<int> dl = DlAfter(p.grid, up.su);
  const int m = static_cast<int>(dl.size());
  if (m == 0) return std::nullopt;
  std::map<int, std::vector<int>> classes;  // DL need -> robots
  for (int i = 0; i < static_cast<int>(p.robots.size()); ++i)
    classes[p.robots[i].dl_prbs].push_back(i);

  Milp milp;
  milp.Maximise(Maximises(p.scheme));
  struct Var {
    int column, need, a, b;
  };
  std::vector<Var> vars;
  for (const auto& [need, members] : classes) {
    std::vector<int> cols;
    for (int a = 0; a < m; ++a) {
      for (int b = a; b < m; ++b) {
        if (a != b && (!p.allow_split || need < 2)) continue;
        if (a == b && need > p.capacity) continue;
        const auto w = RobotObjective(p, dl[b] + 1 - up.s0, dl[a] - up.su - 1);
        if (!w) continue;
        const int col = milp.AddVariable(0, static_cast<double>(members.size()), *w, true);
        vars.push_back({col, need, a, b});
        cols.push_back(col);
      }
    }
    if (cols.empty()) return std::nullopt;
    milp.AddConstraint(cols, std::vector<double>(cols.size(), 1.0), Milp::Sense::kEqual,
                       static_cast<double>(members.size()));
  }
  // Exact capacity of every window [x, y] of DL slots: robots inside it bring their whole need,
  // robots that span past it bring the PRB fixed at each end that falls inside.
  for (int x = 0; x < m; ++x) {
    for (int y = x; y < m; ++y) {
      std::vector<int> cols;
      std::vector<double> coef;
      for (const Var& v : vars) {
        double load = 0;
        if (x <= v.a && v.b <= y) {
          load = v.need;
        } else if (v.a != v.b) {
          load = (x <= v.a && v.a <= y) + (x <= v.b && v.b <= y);
        }
        if (load > 0) cols.push_back(v.column), coef.push_back(load);
      }
      if (!cols.empty()) {
        milp.AddConstraint(cols, coef, Milp::Sense::kLessEqual,
                           static_cast<double>(p.capacity) * (y - x + 1));
      }
    }
  }
  const Milp::Solution s = milp.Solve({time_limit_s, 1e-9});
  if (s.status == Milp::Solution::Status::kInfeasible ||
      s.status == Milp::Solution::Status::kNoSolution) {
    return std::nullopt;
  }
  ClassResult r{s.objective, std::vector<std::pair<int, int>>(p.robots.size()), s.status, s.gap};
  std::map<int, std::size_t> next;  // per class: next member to place
  for (const Var& v : vars) {
    const int count = static_cast<int>(std::lround(s.values[v.column]));
    const auto& members = classes[v.need];
    for (int c = 0; c < count; ++c) r.interval[members[next[v.need]++]] = {dl[v.a], dl[v.b]};
  }
  return r;
}

// A bound on any plan with this uplink choice: every robot at its own best (first, last) DL
// pair, capacity ignored. Upper bound when maximising, lower bound when minimising.
std::optional<double> ChoiceBound(const SlotProblem& p, const UplinkChoice& up) {
  const std::vector<int> dl = DlAfter(p.grid, up.su);
  std::map<int, int> classes;
  for (const auto& r : p.robots) ++classes[r.dl_prbs];
  double bound = 0.0;
  for (const auto& [need, count] : classes) {
    std::optional<double> best;
    for (std::size_t a = 0; a < dl.size(); ++a) {
      for (std::size_t b = a; b < dl.size(); ++b) {
        if (a != b && (!p.allow_split || need < 2)) continue;
        const auto w = RobotObjective(p, dl[b] + 1 - up.s0, dl[a] - up.su - 1);
        if (w && (!best || Better(p, *w, *best))) best = w;
      }
    }
    if (!best) return std::nullopt;  // some class has no allowed pair: infeasible
    bound += count * *best;
  }
  return bound;
}

core::Result<SlotPlan> SolveClasses(const SlotProblem& p, double time_limit_s) {
  const auto start = Clock::now();
  // Candidate uplink choices, most promising bound first; a choice whose bound cannot beat the
  // incumbent is skipped (the search stays exact).
  std::vector<std::pair<double, UplinkChoice>> candidates;
  const bool smallest_only = SmallestLastUlDominates(p);
  for (int s0 : p.grid.ul_slots()) {
    for (UplinkChoice& choice : UplinkChoices(p, s0, smallest_only)) {
      if (auto bound = ChoiceBound(p, choice)) candidates.emplace_back(*bound, std::move(choice));
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](const auto& x, const auto& y) { return Better(p, x.first, y.first); });
  std::optional<SlotPlan> best;
  bool proven = true;
  double worst_gap = 0.0;
  for (const auto& [bound, choice] : candidates) {
    if (best && !Better(p, bound, best->objective)) break;
    auto classes = SolveClassesFor(p, choice, time_limit_s);
    if (!classes) continue;
    auto down = FillDownlink(p, classes->interval);
    if (!down) {
      return core::RuntimeFailure(
          fmt::format("class solution for s0 = {}, sU = {} could not be laid out in PRBs",
                      choice.s0, choice.su),
          core::AtKey("solver"));
    }
    proven = proven && classes->status == Milp::Solution::Status::kOptimal;
    worst_gap = std::max(worst_gap, classes->gap);
    SlotPlan plan;
    plan.robots.resize(p.robots.size());
    for (std::size_t i = 0; i < p.robots.size(); ++i) {
      plan.robots[i].ul = choice.ul[i];
      plan.robots[i].dl = (*down)[i];
    }
    QOCSIM_TRY(Evaluate(p, plan));
    if (!best || Better(p, plan.objective, best->objective)) best = std::move(plan);
  }
  if (!best) return Infeasible(p, "class");
  best->solver = "class";
  best->status = proven ? PlanStatus::kOptimal : PlanStatus::kFeasible;
  best->gap = worst_gap;
  return Finish(p, std::move(*best), start);
}

// The paper's per-robot ILP, time-indexed.
core::Result<SlotPlan> SolveMilp(const SlotProblem& p, double time_limit_s) {
  const auto start = Clock::now();
  const network::SlotGrid& g = p.grid;
  const int n = static_cast<int>(p.robots.size());
  const std::vector<int>& ul = g.ul_slots();
  const std::vector<int>& dl = g.dl_slots();
  const double R = p.capacity;
  Milp milp;
  milp.Maximise(Maximises(p.scheme));
  // Global selectors: a[j] = 1 iff UL slot j is s0, b[j] = 1 iff it is sU.
  std::vector<int> a(ul.size()), b(ul.size());
  std::vector<int> ones_a, ones_b;
  for (std::size_t j = 0; j < ul.size(); ++j) {
    a[j] = milp.AddVariable(0, 1, 0, true, fmt::format("s0_{}", ul[j]));
    b[j] = milp.AddVariable(0, 1, 0, true, fmt::format("sU_{}", ul[j]));
  }
  milp.AddConstraint(a, std::vector<double>(a.size(), 1.0), Milp::Sense::kEqual, 1);
  milp.AddConstraint(b, std::vector<double>(b.size(), 1.0), Milp::Sense::kEqual, 1);
  {  // s0 <= sU
    std::vector<int> cols;
    std::vector<double> coef;
    for (std::size_t j = 0; j < ul.size(); ++j) {
      cols.push_back(a[j]), coef.push_back(ul[j]);
      cols.push_back(b[j]), coef.push_back(-ul[j]);
    }
    milp.AddConstraint(cols, coef, Milp::Sense::kLessEqual, 0);
  }
  std::vector<std::vector<int>> x(n, std::vector<int>(ul.size())), zu = x;
  std::vector<std::vector<int>> y(n, std::vector<int>(dl.size())), zd = y, first = y, last = y;
  std::vector<std::vector<int>> slot_cols(g.slots_per_period());
  std::vector<std::vector<int>> ul_users(ul.size());
  for (int i = 0; i < n; ++i) {
    const RobotDemand& d = p.robots[i];
    std::vector<int> xs, ys;
    for (std::size_t j = 0; j < ul.size(); ++j) {
      x[i][j] = milp.AddVariable(0, d.ul_prbs, 0, true);
      zu[i][j] = milp.AddVariable(0, 1, 0, true);
      xs.push_back(x[i][j]);
      slot_cols[ul[j]].push_back(x[i][j]);
      ul_users[j].push_back(zu[i][j]);
      milp.AddConstraint({x[i][j], zu[i][j]}, {1.0, -static_cast<double>(d.ul_prbs)},
                         Milp::Sense::kLessEqual, 0);
      milp.AddConstraint({zu[i][j], x[i][j]}, {1.0, -1.0}, Milp::Sense::kLessEqual, 0);
      // Only between s0 and sU: zu <= sum_{j' <= j} a, zu <= sum_{j' >= j} b.
      std::vector<int> cols{zu[i][j]};
      std::vector<double> coef{1.0};
      for (std::size_t k = 0; k <= j; ++k) cols.push_back(a[k]), coef.push_back(-1.0);
      milp.AddConstraint(cols, coef, Milp::Sense::kLessEqual, 0);
      cols = {zu[i][j]};
      coef = {1.0};
      for (std::size_t k = j; k < ul.size(); ++k) cols.push_back(b[k]), coef.push_back(-1.0);
      milp.AddConstraint(cols, coef, Milp::Sense::kLessEqual, 0);
    }
    milp.AddConstraint(xs, std::vector<double>(xs.size(), 1.0), Milp::Sense::kEqual, d.ul_prbs);
    if (!p.allow_split) {
      milp.AddConstraint(zu[i], std::vector<double>(ul.size(), 1.0), Milp::Sense::kEqual, 1);
    }
    std::vector<int> fs, ls;
    for (std::size_t j = 0; j < dl.size(); ++j) {  // columns first: the rows refer ahead
      y[i][j] = milp.AddVariable(0, d.dl_prbs, 0, true);
      zd[i][j] = milp.AddVariable(0, 1, 0, true);
      first[i][j] = milp.AddVariable(0, 1, 0, true);
      last[i][j] = milp.AddVariable(0, 1, 0, true);
    }
    for (std::size_t j = 0; j < dl.size(); ++j) {
      ys.push_back(y[i][j]);
      fs.push_back(first[i][j]);
      ls.push_back(last[i][j]);
      slot_cols[dl[j]].push_back(y[i][j]);
      milp.AddConstraint({y[i][j], zd[i][j]}, {1.0, -static_cast<double>(d.dl_prbs)},
                         Milp::Sense::kLessEqual, 0);
      milp.AddConstraint({zd[i][j], y[i][j]}, {1.0, -1.0}, Milp::Sense::kLessEqual, 0);
      milp.AddConstraint({first[i][j], zd[i][j]}, {1.0, -1.0}, Milp::Sense::kLessEqual, 0);
      milp.AddConstraint({last[i][j], zd[i][j]}, {1.0, -1.0}, Milp::Sense::kLessEqual, 0);
      // DL used only between the robot's first and last, and only after sU.
      std::vector<int> cols{zd[i][j]};
      std::vector<double> coef{1.0};
      for (std::size_t k = 0; k <= j; ++k) cols.push_back(first[i][k]), coef.push_back(-1.0);
      milp.AddConstraint(cols, coef, Milp::Sense::kLessEqual, 0);
      cols = {zd[i][j]};
      coef = {1.0};
      for (std::size_t k = j; k < dl.size(); ++k) cols.push_back(last[i][k]), coef.push_back(-1.0);
      milp.AddConstraint(cols, coef, Milp::Sense::kLessEqual, 0);
      cols = {zd[i][j]};
      coef = {1.0};
      for (std::size_t k = 0; k < ul.size(); ++k) {
        if (ul[k] < dl[j]) cols.push_back(b[k]), coef.push_back(-1.0);
      }
      milp.AddConstraint(cols, coef, Milp::Sense::kLessEqual, 0);
    }
    milp.AddConstraint(ys, std::vector<double>(ys.size(), 1.0), Milp::Sense::kEqual, d.dl_prbs);
    milp.AddConstraint(fs, std::vector<double>(fs.size(), 1.0), Milp::Sense::kEqual, 1);
    milp.AddConstraint(ls, std::vector<double>(ls.size(), 1.0), Milp::Sense::kEqual, 1);
    if (!p.allow_split) {
      milp.AddConstraint(zd[i], std::vector<double>(dl.size(), 1.0), Milp::Sense::kEqual, 1);
    }
    // Delay selection: one (e2e, alloc) table point, linked exactly to the slots.
    //   e2e   = sum (j + 1) last_j - sum j a_j,   alloc = sum j first_j - sum j b_j - 1.
    std::vector<int> e2e_cols, alloc_cols, sel;
    std::vector<double> e2e_coef, alloc_coef;
    for (std::size_t j = 0; j < dl.size(); ++j) {
      e2e_cols.push_back(last[i][j]), e2e_coef.push_back(dl[j] + 1);
      alloc_cols.push_back(first[i][j]), alloc_coef.push_back(dl[j]);
    }
    for (std::size_t j = 0; j < ul.size(); ++j) {
      e2e_cols.push_back(a[j]), e2e_coef.push_back(-ul[j]);
      alloc_cols.push_back(b[j]), alloc_coef.push_back(-ul[j]);
    }
    for (const auto& [key, entry] : p.qoc.entries()) {
      const int e2e = key.first;
      const int alloc = key.second;
      const auto w = RobotObjective(p, e2e, alloc < 0 ? 0 : alloc);
      if (!w) continue;
      const int t = milp.AddVariable(0, 1, *w, true);
      sel.push_back(t);
      e2e_cols.push_back(t), e2e_coef.push_back(-e2e);
      if (p.qoc.rule() == ReliabilityRule::kAlloc)
        alloc_cols.push_back(t), alloc_coef.push_back(-alloc);
    }
    if (sel.empty()) return Infeasible(p, "milp");
    milp.AddConstraint(sel, std::vector<double>(sel.size(), 1.0), Milp::Sense::kEqual, 1);
    milp.AddConstraint(e2e_cols, e2e_coef, Milp::Sense::kEqual, 0);
    if (p.qoc.rule() == ReliabilityRule::kAlloc) {
      milp.AddConstraint(alloc_cols, alloc_coef, Milp::Sense::kEqual, 1);
    }
  }
  for (std::size_t j = 0; j < ul.size(); ++j) {  // s0 and sU are used slots
    std::vector<int> cols = ul_users[j];
    std::vector<double> coef(cols.size(), 1.0);
    cols.push_back(a[j]), coef.push_back(-1.0);
    milp.AddConstraint(cols, coef, Milp::Sense::kGreaterEqual, 0);
    cols.back() = b[j];
    milp.AddConstraint(cols, coef, Milp::Sense::kGreaterEqual, 0);
  }
  for (const auto& cols : slot_cols) {
    if (!cols.empty()) {
      milp.AddConstraint(cols, std::vector<double>(cols.size(), 1.0), Milp::Sense::kLessEqual, R);
    }
  }
  // Root cuts cost more than they save on this model (measured: 4x slower on small fleets).
  const Milp::Solution s = milp.Solve({time_limit_s, 1e-9, false});
  if (s.status == Milp::Solution::Status::kInfeasible) return Infeasible(p, "milp");
  if (s.status == Milp::Solution::Status::kNoSolution) {
    SlotPlan plan;
    plan.solver = "milp";
    plan.status = PlanStatus::kNoSolution;
    plan.reason = s.violated > 0 ? fmt::format("CBC's solution broke {} rows or bounds", s.violated)
                                 : fmt::format("no feasible plan found within {} s", time_limit_s);
    plan.solve_ms = MsSince(start);
    return plan;
  }
  SlotPlan plan;
  plan.robots.resize(n);
  for (int i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < ul.size(); ++j) {
      const int v = static_cast<int>(s.values[x[i][j]]);
      if (v > 0) plan.robots[i].ul.push_back({ul[j], v});
    }
    for (std::size_t j = 0; j < dl.size(); ++j) {
      const int v = static_cast<int>(s.values[y[i][j]]);
      if (v > 0) plan.robots[i].dl.push_back({dl[j], v});
    }
  }
  plan.solver = "milp";
  plan.status = s.status;
  plan.gap = s.gap;
  return Finish(p, std::move(plan), start);
}

}  // namespace

core::Result<SlotPlan> Solve(const SlotProblem& p, const SolveOptions& options) {
  QOCSIM_TRY(Validate(p));
  bool equal_dl = true;
  for (const auto& r : p.robots) equal_dl = equal_dl && r.dl_prbs == p.robots[0].dl_prbs;
  const bool greedy_exact = p.scheme == Scheme::kMinDelay && (p.allow_split || equal_dl);
  switch (options.solver) {
    case SolverKind::kAuto:
      return greedy_exact ? SolveGreedy(p) : SolveClasses(p, options.time_limit_s);
    case SolverKind::kGreedy:
      if (!greedy_exact) {
        return core::BadInput(
            "the greedy solver is exact only for scheme 2 (with splitting or "
            "equal DL needs); use class or milp",
            core::AtKey("solver"));
      }
      return SolveGreedy(p);
    case SolverKind::kClass:
      return SolveClasses(p, options.time_limit_s);
    case SolverKind::kMilp:
      return SolveMilp(p, options.time_limit_s);
  }
  return core::BadInput("unknown solver", core::AtKey("solver"));
}

const char* ToString(SolverKind kind) { return core::NameOf(kSolverNames, kind); }
core::Result<SolverKind> ParseSolverKind(const std::string& text) {
  auto k = core::ParseName(kSolverNames, text, "solver");
  if (!k.ok()) return core::BadInput(k.error().message, core::AtKey("solver"));
  return k;
}

}  // namespace qocsim::scheduler
