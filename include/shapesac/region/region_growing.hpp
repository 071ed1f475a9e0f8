// shapesac/region/region_growing.hpp — region growing as three small concepts.
//
// Paper 001, Eq. 4 and Fig. 5: from a seed, accept each neighbour that
// belongs to the seed's region, search the neighbours of every newly accepted
// point, and stop when no neighbour qualifies; then the next seed. The loop
// knows nothing about planes: it is parameterised by (cf. CGAL
// Shape_detection's NeighborQuery / RegionType / SeedMap)
//
//   NeighbourQuery   Index size() const;
//                    template <class F> void for_each_neighbour(Index i, F&& f) const;   // f(Index j)
//   RegionPredicate  bool begin(Index seed);                  // may refuse a seed
//                    bool accept(Index from, Index candidate); // Eq. 4 for planes
//                    optional: void added(Index i);           // a running model may update
//                    optional: bool keep(const std::vector<Index>& region);  // final verdict
//   SeedOrder        std::optional<Index> next();              // seeds, best first
//
// A region's points are labelled with the region's number; points of a region
// that `keep` or the size limit refuses are released (they may join a later
// region) and never become seeds again, so every point seeds at most once.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/core/types.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace shapesac::region {

inline constexpr std::int32_t kUnassigned = -1;

struct GrowingOptions {
    /// Regions with fewer points are released.
    std::size_t min_region_size = 1;
    /// Growing stops after this many regions.
    std::size_t max_regions = std::numeric_limits<std::size_t>::max();
    /// Visit order inside a region. Depth first (the default) keeps a large
    /// frame's data in cache; breadth first grows compact blobs, which a
    /// predicate that refits its model from the points added so far needs (a
    /// depth-first snake is a poorly conditioned sample). A predicate that
    /// compares with the seed only gives the same regions either way.
    bool breadth_first = false;
    /// Wall-clock budget: checked before every seed that follows a grown
    /// region (and every 64 seeds), so growing returns within it plus one
    /// region, with Regions::deadline_reached set. Unset: no deadline.
    std::optional<double> time_budget_ms;

    void validate() const {
        if (min_region_size == 0) shapesac::detail::throw_invalid("GrowingOptions::min_region_size must be >= 1 (got 0)");
        if (max_regions == 0) shapesac::detail::throw_invalid("GrowingOptions::max_regions must be >= 1 (got 0)");
        if (time_budget_ms && !(*time_budget_ms >= 0.0))
            shapesac::detail::throw_invalid("GrowingOptions::time_budget_ms must be >= 0 (got " + std::to_string(*time_budget_ms) + ")");
    }
};

/// What grow_regions returns: members per region (in growing order, seed
/// first) and a label per point (region number or kUnassigned).
struct Regions {
    std::vector<std::vector<Index>> members;
    std::vector<std::int32_t> labels;
    std::vector<Index> seeds;          ///< the seed of each region
    std::size_t seeds_offered = 0;     ///< seeds the order produced
    std::size_t seeds_refused = 0;     ///< refused by the predicate's begin()
    std::size_t seeds_taken = 0;       ///< already inside a region (or barred)
    std::size_t regions_released = 0;  ///< grown but refused (too small or keep())
    bool deadline_reached = false;     ///< GrowingOptions::time_budget_ms ran out before the seeds did

    std::size_t size() const noexcept { return members.size(); }
};

// ---- seed orders -----------------------------------------------------------

/// Seeds in a given order (e.g. PSO particles, best first).
class SeedList {
public:
    explicit SeedList(std::vector<Index> seeds) : seeds_(std::move(seeds)) {}
    std::optional<Index> next() {
        if (at_ >= seeds_.size()) return std::nullopt;
        return seeds_[at_++];
    }

private:
    std::vector<Index> seeds_;
    std::size_t at_ = 0;
};

/// Every point in index order (the exhaustive baseline).
class IndexOrder {
public:
    explicit IndexOrder(Index size) : size_(size) {}
    std::optional<Index> next() {
        if (at_ >= size_) return std::nullopt;
        return at_++;
    }

private:
    Index size_;
    Index at_ = 0;
};

/// Every point by ascending score (e.g. SPD volume: the flattest first); ties by index.
class ScoreOrder {
public:
    explicit ScoreOrder(const std::vector<float>& score) : order_(score.size()) {
        std::iota(order_.begin(), order_.end(), Index(0));
        std::stable_sort(order_.begin(), order_.end(), [&](Index a, Index b) { return score[a] < score[b]; });
    }
    std::optional<Index> next() {
        if (at_ >= order_.size()) return std::nullopt;
        return order_[at_++];
    }

private:
    std::vector<Index> order_;
    std::size_t at_ = 0;
};

namespace detail {
template <class P, class = void>
struct has_added : std::false_type {};
template <class P>
struct has_added<P, std::void_t<decltype(std::declval<P&>().added(Index{}))>> : std::true_type {};
template <class P, class = void>
struct has_keep : std::false_type {};
template <class P>
struct has_keep<P, std::void_t<decltype(std::declval<P&>().keep(std::declval<const std::vector<Index>&>()))>> : std::true_type {};
}  // namespace detail

namespace detail {

/// The seed loop shared by every flood strategy: seeds, refusals, the size
/// limit and keep(), releases and the deadline. `flood(seed, label, labels,
/// region)` adds the seed's region to `region` (the seed is already in it and
/// labelled), labelling each point it accepts.
template <class Predicate, class Order, class Flood>
Regions grow_regions_with(Index n, Predicate& predicate, Order& order, const GrowingOptions& options, Flood&& flood) {
    options.validate();
    Regions out;
    out.labels.assign(n, kUnassigned);
    std::vector<std::uint8_t> barred(n, 0);  // released points never seed again
    std::vector<Index> region;
    const Stopwatch clock;
    bool grew_since_check = false;
    while (out.members.size() < options.max_regions) {
        if (options.time_budget_ms && (grew_since_check || out.seeds_offered % 64 == 0)) {
            grew_since_check = false;
            if (clock.elapsed_ms() >= *options.time_budget_ms) {
                out.deadline_reached = true;
                break;
            }
        }
        const std::optional<Index> seed = order.next();
        if (!seed) break;
        ++out.seeds_offered;
        if (*seed >= n) shapesac::detail::throw_invalid("grow_regions: seed " + std::to_string(*seed) + " out of range " + std::to_string(n));
        if (out.labels[*seed] != kUnassigned || barred[*seed]) {
            ++out.seeds_taken;
            continue;
        }
        if (!predicate.begin(*seed)) {
            ++out.seeds_refused;
            barred[*seed] = 1;
            continue;
        }
        const auto label = std::int32_t(out.members.size());
        grew_since_check = true;
        region.clear();
        region.push_back(*seed);
        out.labels[*seed] = label;
        if constexpr (has_added<Predicate>::value) predicate.added(*seed);
        flood(*seed, label, out.labels, region);
        bool keep = region.size() >= options.min_region_size;
        if constexpr (has_keep<Predicate>::value)
            if (keep) keep = predicate.keep(region);
        if (!keep) {
            for (const Index i : region) {
                out.labels[i] = kUnassigned;
                barred[i] = 1;
            }
            ++out.regions_released;
            continue;
        }
        out.members.push_back(std::move(region));
        out.seeds.push_back(*seed);
        region = std::vector<Index>();  // moved from: start the next region empty
    }
    return out;
}

}  // namespace detail

/// Grows regions from the seeds in `order` (paper 001, Eq. 4 with the
/// predicate of plane_region.hpp; any predicate works). Deterministic: the
/// result depends only on the query, the predicate and the seed order.
template <class Query, class Predicate, class Order>
Regions grow_regions(const Query& query, Predicate& predicate, Order& order, const GrowingOptions& options = {}) {
    std::vector<Index> stack;
    const auto flood = [&](Index seed, std::int32_t label, std::vector<std::int32_t>& labels, std::vector<Index>& region) {
        const auto visit = [&](Index from, bool push) {
            query.for_each_neighbour(from, [&](Index j) {
                if (labels[j] != kUnassigned || !predicate.accept(from, j)) return;
                labels[j] = label;
                region.push_back(j);
                if (push) stack.push_back(j);
                if constexpr (detail::has_added<Predicate>::value) predicate.added(j);
            });
        };
        if (options.breadth_first) {
            // `region` doubles as the queue: points before `head` are expanded.
            for (std::size_t head = 0; head < region.size(); ++head) visit(region[head], false);
        } else {
            stack.assign(1, seed);
            while (!stack.empty()) {
                const Index from = stack.back();
                stack.pop_back();
                visit(from, true);
            }
        }
    };
    return detail::grow_regions_with(query.size(), predicate, order, options, flood);
}

}  // namespace shapesac::region
