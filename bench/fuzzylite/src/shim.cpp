// A tiny C ABI over fuzzylite for the side-by-side bench and the tests: an
// engine built from a rule base of one or two inputs with triangular terms
// and one rule per combination of input terms (as fsmc's rule bases), or
// read from FLL text; both evaluated and freed by the same two functions.
#include <fl/Headers.h>
#include <sstream>
#include <string>

namespace {

std::string name(const char* prefix, int k) {
    std::ostringstream s;
    s << prefix << k;
    return s.str();
}

const char* const INPUT_NAMES[] = {"s", "ds"};
const char* const TERM_PREFIX[] = {"S", "R"};

}  // namespace

extern "C" {

// kind 0: Takagi–Sugeno, each output term a Constant at its peak `outputs[3k + 1]`,
// no aggregation, weighted average (fsmc's centre of average); kind 1:
// Mamdani, triangular output terms, min implication, max aggregation,
// centroid at `resolution` samples. `conjunction` 0 = Minimum, 1 =
// AlgebraicProduct. Input v has `n_terms[v]` triangles [a, b, c] (packed in
// `terms`, input 0's first) on [universes[2v], universes[2v + 1]]; `rules`
// holds the output term of each combination of input terms, row-major
// (input 0's term outermost). `n_inputs` is 1 or 2. Null on failure.
void* fsmc_fl_new(int kind, int conjunction, int n_inputs, const int* n_terms, const double* terms,
                  const double* universes, int n_outputs, const double* outputs, double out_lo,
                  double out_hi, const int* rules, int resolution) {
    if (n_inputs < 1 || n_inputs > 2) return 0;
    fl::Engine* e = 0;
    try {
        e = new fl::Engine("fsmc");
        const double* t = terms;
        for (int v = 0; v < n_inputs; ++v) {
            fl::InputVariable* in =
                new fl::InputVariable(INPUT_NAMES[v], universes[2 * v], universes[2 * v + 1]);
            for (int i = 0; i < n_terms[v]; ++i, t += 3) {
                in->addTerm(new fl::Triangle(name(TERM_PREFIX[v], i), t[0], t[1], t[2]));
            }
            e->addInputVariable(in);
        }
        fl::OutputVariable* out = new fl::OutputVariable("u", out_lo, out_hi);
        for (int k = 0; k < n_outputs; ++k) {
            const double* o = outputs + 3 * k;
            if (kind == 0) {
                out->addTerm(new fl::Constant(name("O", k), o[1]));
            } else {
                out->addTerm(new fl::Triangle(name("O", k), o[0], o[1], o[2]));
            }
        }
        out->setDefaultValue(0.0);
        if (kind == 0) {
            out->setAggregation(fl::null);
            out->setDefuzzifier(new fl::WeightedAverage("TakagiSugeno"));
        } else {
            out->setAggregation(new fl::Maximum);
            out->setDefuzzifier(new fl::Centroid(resolution));
        }
        e->addOutputVariable(out);
        fl::RuleBlock* rb = new fl::RuleBlock("rules");
        if (conjunction == 1) {
            rb->setConjunction(new fl::AlgebraicProduct);
        } else {
            rb->setConjunction(new fl::Minimum);
        }
        rb->setDisjunction(new fl::Maximum);
        rb->setImplication(kind == 0 ? fl::null : new fl::Minimum);
        rb->setActivation(new fl::General);
        const int m = n_inputs == 2 ? n_terms[1] : 1;
        for (int i = 0; i < n_terms[0]; ++i) {
            for (int j = 0; j < m; ++j) {
                std::ostringstream r;
                r << "if s is " << name("S", i);
                if (n_inputs == 2) r << " and ds is " << name("R", j);
                r << " then u is " << name("O", rules[i * m + j]);
                rb->addRule(fl::Rule::parse(r.str(), e));
            }
        }
        e->addRuleBlock(rb);
        return e;
    } catch (...) {
        delete e;
        return 0;
    }
}

// An engine read from FLL text by fuzzylite's own importer (the test of
// `fsmc import`); `resolution` > 0 replaces every integral defuzzifier's.
void* fsmc_fl_from_fll(const char* text, int resolution) {
    try {
        fl::Engine* e = fl::FllImporter().fromString(text);
        if (resolution > 0) {
            for (std::size_t i = 0; i < e->numberOfOutputVariables(); ++i) {
                fl::IntegralDefuzzifier* d =
                    dynamic_cast<fl::IntegralDefuzzifier*>(e->getOutputVariable(i)->getDefuzzifier());
                if (d) d->setResolution(resolution);
            }
        }
        return e;
    } catch (...) {
        return 0;
    }
}

// The first output of an engine at inputs `x` (in the engine's input order).
double fsmc_fl_eval_engine(void* p, const double* x, int n) {
    fl::Engine* e = static_cast<fl::Engine*>(p);
    for (int i = 0; i < n && i < (int)e->numberOfInputVariables(); ++i) {
        e->getInputVariable(i)->setValue(x[i]);
    }
    e->process();
    return e->getOutputVariable(0)->getValue();
}

void fsmc_fl_free_engine(void* p) { delete static_cast<fl::Engine*>(p); }
}
