// shapesac/region/pso_seeds.hpp — particle swarm optimisation of the SPD seeds, paper 001 §III-B.
//
// Particles live in image coordinates (w = column, h = row) and are the
// reference points of the SPD (Eq. 5: position x, velocity v, personal best
// pbest). The fitness of a particle on plane k of the previous step is the
// Gaussian around that plane's image gravity position (Eq. 6); velocities
// follow the inertia / cognitive / social rule (Eq. 7) towards pbest and the
// local best lbest of the particle's group, and positions move by the velocity
// (Eq. 8). Once more than epsilon planes are known, the lowest-fitness
// particles are mutated (re-drawn uniformly) so the swarm keeps exploring.
//
// Choices the paper leaves open (documented defaults):
//  * "local bests": the swarm is split into `local_bests` groups of
//    consecutive particles (200 / 20 = 10 each); lbest is the best pbest of
//    the group.
//  * w, c1, c2: Clerc and Kennedy's constriction values (0.7298, 1.49618).
//  * one PSO cycle per frame (the swarm persists between frames); pbest is
//    re-scored on each new fitness landscape because the planes move.
//  * speed clamped to max_speed_px; positions clamped to the image.
// Deterministic: all randomness from one shapesac::Random seeded at construction.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/random.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

namespace shapesac::region {

struct PsoOptions {
    std::size_t particles = 200;  ///< paper 001, §IV
    std::size_t local_bests = 20; ///< paper 001, §IV: groups with their own lbest
    double inertia = 0.7298;      ///< w in Eq. 7
    double c1 = 1.49618;          ///< cognitive weight (towards pbest)
    double c2 = 1.49618;          ///< social weight (towards lbest)
    double sigma_px = 12.0;       ///< sigma of Eq. 6, pixels
    double max_speed_px = 16.0;   ///< |v| per axis per cycle
    std::size_t cycles_per_frame = 1;
    std::size_t mutation_planes = 2;  ///< epsilon: mutate once more planes than this are known
    double mutation_share = 0.1;      ///< share of the swarm (lowest fitness) mutated per cycle

    void validate() const {
        using shapesac::detail::require;
        if (particles == 0) shapesac::detail::throw_invalid("PsoOptions::particles must be >= 1 (got 0)");
        if (particles > 1000000) require(false, "PsoOptions::particles", "<= 1000000", particles);
        if (local_bests == 0 || local_bests > particles)
            shapesac::detail::throw_invalid("PsoOptions::local_bests must be in [1, particles] (got " + std::to_string(local_bests) + ")");
        if (!(inertia >= 0.0 && inertia < 2.0)) require(false, "PsoOptions::inertia", "in [0, 2)", inertia);
        if (!(c1 >= 0.0 && c1 <= 4.0)) require(false, "PsoOptions::c1", "in [0, 4]", c1);
        if (!(c2 >= 0.0 && c2 <= 4.0)) require(false, "PsoOptions::c2", "in [0, 4]", c2);
        if (!(sigma_px > 0.0) || !std::isfinite(sigma_px)) require(false, "PsoOptions::sigma_px", "a finite number > 0", sigma_px);
        if (!(max_speed_px > 0.0) || !std::isfinite(max_speed_px)) require(false, "PsoOptions::max_speed_px", "a finite number > 0", max_speed_px);
        if (cycles_per_frame > 1000) require(false, "PsoOptions::cycles_per_frame", "<= 1000", cycles_per_frame);
        if (!(mutation_share >= 0.0 && mutation_share <= 1.0)) require(false, "PsoOptions::mutation_share", "in [0, 1]", mutation_share);
    }
};

/// A plane of the previous step as PSO sees it: its image gravity position.
struct GravityPosition {
    double w = 0.0;  ///< column
    double h = 0.0;  ///< row
};

/// Eq. 6 over the planes of the previous step. With a label image (plane
/// index per pixel, -1 for none) a particle on plane k scores f_k ("f_k in
/// Pi_k") and a particle on no plane scores 0; without one it scores the best f_k.
class PsoFitness {
public:
    PsoFitness() = default;
    PsoFitness(std::vector<GravityPosition> gravity, double sigma_px, const std::vector<std::int32_t>* labels = nullptr, int width = 0,
               int height = 0)
        : gravity_(std::move(gravity)), sigma_(sigma_px), labels_(labels), width_(width), height_(height) {
        if (!(sigma_px > 0.0) || !std::isfinite(sigma_px)) shapesac::detail::require(false, "sigma_px", "a finite number > 0", sigma_px);
        if (labels && (width <= 0 || height <= 0 || labels->size() != std::size_t(width) * std::size_t(height)))
            shapesac::detail::throw_invalid("PsoFitness: the label image must hold width * height labels");
    }

    std::size_t planes() const noexcept { return gravity_.size(); }

    /// Eq. 6 for plane k at (w, h).
    double plane_fitness(std::size_t k, double w, double h) const noexcept {
        const double dw = w - gravity_[k].w, dh = h - gravity_[k].h;
        return std::exp(-(dh * dh + dw * dw) / (2.0 * sigma_ * sigma_)) / (2.0 * 3.14159265358979323846 * sigma_ * sigma_);
    }

    double operator()(double w, double h) const noexcept {
        if (gravity_.empty()) return 0.0;
        if (labels_) {
            const long col = std::lround(w), row = std::lround(h);
            if (col < 0 || row < 0 || col >= width_ || row >= height_) return 0.0;
            const std::int32_t k = (*labels_)[std::size_t(row) * std::size_t(width_) + std::size_t(col)];
            return k >= 0 && std::size_t(k) < gravity_.size() ? plane_fitness(std::size_t(k), w, h) : 0.0;
        }
        double best = 0.0;
        for (std::size_t k = 0; k < gravity_.size(); ++k) best = std::max(best, plane_fitness(k, w, h));
        return best;
    }

private:
    std::vector<GravityPosition> gravity_;
    double sigma_ = 1.0;
    const std::vector<std::int32_t>* labels_ = nullptr;
    int width_ = 0, height_ = 0;
};

struct Particle {
    double w = 0.0, h = 0.0;            ///< x_m (Eq. 5)
    double vw = 0.0, vh = 0.0;          ///< v_m
    double best_w = 0.0, best_h = 0.0;  ///< pbest_m
    double fitness = 0.0;               ///< at x_m on the latest landscape
    double best_fitness = 0.0;          ///< at pbest_m on the latest landscape
};

class PsoSeeds {
public:
    /// Particles uniform over a width x height image, velocities uniform in
    /// [-max_speed, max_speed]; `seed` fixes every random choice.
    PsoSeeds(int width, int height, const PsoOptions& options = {}, std::uint64_t seed = 1)
        : options_(options), width_(width), height_(height), rng_(seed) {
        options_.validate();
        if (width <= 0 || height <= 0)
            shapesac::detail::throw_invalid("PsoSeeds: the image must be at least 1 x 1 (got " + std::to_string(width) + " x " +
                                            std::to_string(height) + ")");
        particles_.resize(options_.particles);
        for (auto& p : particles_) {
            place_randomly(p);
            p.vw = rng_.uniform(-options_.max_speed_px, options_.max_speed_px);
            p.vh = rng_.uniform(-options_.max_speed_px, options_.max_speed_px);
        }
    }

    const PsoOptions& options() const noexcept { return options_; }
    const std::vector<Particle>& particles() const noexcept { return particles_; }
    int width() const noexcept { return width_; }
    int height() const noexcept { return height_; }

    /// The group (local-best neighbourhood) of particle m: consecutive blocks.
    std::size_t group_of(std::size_t m) const noexcept { return m * options_.local_bests / particles_.size(); }

    /// One frame: `cycles_per_frame` PSO cycles on the landscape of the previous step's planes.
    void update(const PsoFitness& fitness) {
        for (std::size_t c = 0; c < options_.cycles_per_frame; ++c) cycle(fitness);
    }

    /// One PSO cycle: score (Eq. 6), pbest and lbest, mutation, Eqs. 7 and 8.
    void cycle(const PsoFitness& fitness) {
        for (auto& p : particles_) {
            p.fitness = fitness(p.w, p.h);
            p.best_fitness = fitness(p.best_w, p.best_h);  // the landscape moved: re-score pbest
            if (p.fitness > p.best_fitness) {
                p.best_w = p.w;
                p.best_h = p.h;
                p.best_fitness = p.fitness;
            }
        }
        // lbest of each group: its best pbest (ties: the lower index).
        std::vector<std::size_t> lbest(options_.local_bests, std::size_t(-1));
        for (std::size_t m = 0; m < particles_.size(); ++m) {
            std::size_t& g = lbest[group_of(m)];
            if (g == std::size_t(-1) || particles_[m].best_fitness > particles_[g].best_fitness) g = m;
        }
        std::vector<std::uint8_t> mutated(particles_.size(), 0);
        if (fitness.planes() > options_.mutation_planes) {
            const auto count = std::size_t(std::floor(options_.mutation_share * double(particles_.size())));
            std::vector<std::size_t> order(particles_.size());
            std::iota(order.begin(), order.end(), std::size_t(0));
            std::stable_sort(order.begin(), order.end(),
                             [&](std::size_t a, std::size_t b) { return particles_[a].fitness < particles_[b].fitness; });
            for (std::size_t t = 0; t < count; ++t) {
                Particle& p = particles_[order[t]];
                place_randomly(p);
                p.vw = p.vh = 0.0;
                p.fitness = p.best_fitness = fitness(p.w, p.h);
                mutated[order[t]] = 1;
            }
            mutations_ += count;
        }
        const double vmax = options_.max_speed_px;
        for (std::size_t m = 0; m < particles_.size(); ++m) {
            if (mutated[m]) continue;
            Particle& p = particles_[m];
            const Particle& l = particles_[lbest[group_of(m)]];
            const double r1w = rng_.uniform01(), r1h = rng_.uniform01(), r2w = rng_.uniform01(), r2h = rng_.uniform01();
            // Eq. 7
            p.vw = std::clamp(options_.inertia * p.vw + options_.c1 * r1w * (p.best_w - p.w) + options_.c2 * r2w * (l.best_w - p.w), -vmax, vmax);
            p.vh = std::clamp(options_.inertia * p.vh + options_.c1 * r1h * (p.best_h - p.h) + options_.c2 * r2h * (l.best_h - p.h), -vmax, vmax);
            // Eq. 8, kept inside the image (a particle hitting the border stops there).
            p.w += p.vw;
            p.h += p.vh;
            if (p.w < 0.0 || p.w > double(width_ - 1)) {
                p.w = std::clamp(p.w, 0.0, double(width_ - 1));
                p.vw = 0.0;
            }
            if (p.h < 0.0 || p.h > double(height_ - 1)) {
                p.h = std::clamp(p.h, 0.0, double(height_ - 1));
                p.vh = 0.0;
            }
        }
        ++cycles_;
    }

    /// The particles' pixels (row, col), highest fitness first (ties: particle order).
    std::vector<std::pair<int, int>> seed_pixels() const {
        std::vector<std::size_t> order(particles_.size());
        std::iota(order.begin(), order.end(), std::size_t(0));
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return particles_[a].fitness > particles_[b].fitness; });
        std::vector<std::pair<int, int>> out;
        out.reserve(order.size());
        for (const std::size_t m : order) out.emplace_back(int(std::lround(particles_[m].h)), int(std::lround(particles_[m].w)));
        return out;
    }

    /// Mean fitness of the particles on `fitness` (a convergence measure).
    double mean_fitness(const PsoFitness& fitness) const {
        double s = 0.0;
        for (const auto& p : particles_) s += fitness(p.w, p.h);
        return s / double(particles_.size());
    }

    std::size_t cycles() const noexcept { return cycles_; }
    std::size_t mutations() const noexcept { return mutations_; }

private:
    void place_randomly(Particle& p) {
        p.w = rng_.uniform(0.0, double(width_ - 1));
        p.h = rng_.uniform(0.0, double(height_ - 1));
        p.best_w = p.w;
        p.best_h = p.h;
        p.fitness = p.best_fitness = 0.0;
    }

    PsoOptions options_;
    int width_, height_;
    Random rng_;
    std::vector<Particle> particles_;
    std::size_t cycles_ = 0;
    std::size_t mutations_ = 0;
};

}  // namespace shapesac::region
