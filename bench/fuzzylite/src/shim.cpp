// A tiny C ABI over fuzzylite for the side-by-side bench: one input, one
// output, one rule per input term, as fsmc's one-input rule bases.
#include <fl/Headers.h>
#include <sstream>

struct FsmcFl {
    fl::Engine* engine;
    fl::InputVariable* in;
    fl::OutputVariable* out;
};

extern "C" {

// kind 0: Takagi–Sugeno with constant consequents `peaks` and the weighted
// average (fsmc's centre of average); kind 1: Mamdani, min implication, max
// aggregation, centroid at `resolution` samples, consequents `cons` [a, b, c].
void* fsmc_fl_new(int kind, int n, const double* input, const double* cons,
                  double in_lo, double in_hi, double out_lo, double out_hi, int resolution) {
    try {
        FsmcFl* f = new FsmcFl;
        f->engine = new fl::Engine("fsmc");
        f->in = new fl::InputVariable("s", in_lo, in_hi);
        f->out = new fl::OutputVariable("u", out_lo, out_hi);
        for (int i = 0; i < n; ++i) {
            std::ostringstream name;
            name << "T" << i;
            f->in->addTerm(new fl::Triangle(name.str(), input[3 * i], input[3 * i + 1], input[3 * i + 2]));
            std::ostringstream oname;
            oname << "O" << i;
            if (kind == 0) {
                f->out->addTerm(new fl::Constant(oname.str(), cons[3 * i + 1]));
            } else {
                f->out->addTerm(new fl::Triangle(oname.str(), cons[3 * i], cons[3 * i + 1], cons[3 * i + 2]));
            }
        }
        f->engine->addInputVariable(f->in);
        f->out->setDefaultValue(0.0);
        if (kind == 0) {
            f->out->setAggregation(fl::null);
            f->out->setDefuzzifier(new fl::WeightedAverage("TakagiSugeno"));
        } else {
            f->out->setAggregation(new fl::Maximum);
            f->out->setDefuzzifier(new fl::Centroid(resolution));
        }
        f->engine->addOutputVariable(f->out);
        fl::RuleBlock* rb = new fl::RuleBlock("rules");
        rb->setConjunction(new fl::Minimum);
        rb->setDisjunction(new fl::Maximum);
        rb->setImplication(kind == 0 ? fl::null : new fl::Minimum);
        rb->setActivation(new fl::General);
        for (int i = 0; i < n; ++i) {
            std::ostringstream r;
            r << "if s is T" << i << " then u is O" << i;
            rb->addRule(fl::Rule::parse(r.str(), f->engine));
        }
        f->engine->addRuleBlock(rb);
        return f;
    } catch (...) {
        return 0;
    }
}

double fsmc_fl_eval(void* p, double x) {
    FsmcFl* f = static_cast<FsmcFl*>(p);
    f->in->setValue(x);
    f->engine->process();
    return f->out->getValue();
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

// The first output of an FLL engine at inputs `x` (in the file's order).
double fsmc_fl_eval_engine(void* p, const double* x, int n) {
    fl::Engine* e = static_cast<fl::Engine*>(p);
    for (int i = 0; i < n && i < (int)e->numberOfInputVariables(); ++i) {
        e->getInputVariable(i)->setValue(x[i]);
    }
    e->process();
    return e->getOutputVariable(0)->getValue();
}

void fsmc_fl_free_engine(void* p) { delete static_cast<fl::Engine*>(p); }

void fsmc_fl_free(void* p) {
    FsmcFl* f = static_cast<FsmcFl*>(p);
    delete f->engine;
    delete f;
}
}
