// Must NOT compile: a scorer without finish(). The build's contract test
// checks that the compiler's first words name the missing member.
#include <shapesac/consensus/sample_consensus.hpp>
#include <shapesac/models/plane.hpp>

struct NoFinish {
    static constexpr bool kNeedsAllResiduals = false;
    struct Accumulator {};
    void prepare(const shapesac::ScoringContext&) {}
    bool accumulate(Accumulator&, const float*, std::size_t, std::size_t, const shapesac::Score&) const { return true; }
};

int main() {
    shapesac::SampleConsensus<shapesac::Plane<float>, shapesac::UniformSampler, NoFinish> engine;
    (void)engine;
}
