// The keys of an optimisation's settings, declared beside them (engine/optimize/optimize_settings.h).
#include "engine/optimize/optimize_settings.h"

namespace mpstopo {

const SettingsSchema<RuleSettings>& rule_settings_schema() {
  using R = RuleSettings;
  static const SettingsSchema<R> schema = [] {
    SettingsSchema<R> s{"optimize", {}};
    s.keys.push_back(required(number_key("target_mass_ratio", &R::target_mass_ratio, ValueRange::open(0, 1),
                                         "", "MR_end of (22): the mass ratio the design ends at")));
    s.keys.push_back(number_key("initial_ca_radius", &R::initial_ca_radius, ValueRange::closed(1, 20), "",
                                "rc0 of (22): in units of the filter radius, or of l0 without a filter"));
    SettingKey<R> filter =
        number_key("filter_radius", &R::filter_radius, ValueRange::at_least(0), "m",
                   "the design's length scale R of (23); 0: no filter, the rule as published");
    filter.default_text = "3/40 of the domain's shorter side";
    filter.sentinel = automatic_filter_radius;
    s.keys.push_back(filter);
    s.keys.push_back(word_key<R, BondVonMises>(
        "von_mises", &R::von_mises,
        {{"invariant", BondVonMises::invariant}, {"printed", BondVonMises::printed}},
        "invariant: the von Mises stress of the bond's stress state; printed: (18) as printed"));
    s.keys.push_back(word_key<R, ThresholdForm>(
        "threshold", &R::threshold,
        {{"std", ThresholdForm::standard_deviation}, {"printed", ThresholdForm::printed}},
        "the spread of (21): the standard deviation, or (20) as printed (std / sqrt(N))"));
    s.keys.push_back(word_key<R, MassControl>(
        "mass_control", &R::mass_control,
        {{"evolution_rate", MassControl::evolution_rate}, {"none", MassControl::none}},
        "evolution_rate: the mass falls at the evolution rate; none: the rule as printed"));
    s.keys.push_back(
        number_key("evolution_rate", &R::evolution_rate, ValueRange::open_closed(0, 1), "",
                   "the fraction of the structural cells the mass may fall by per stage; the cap on births"));
    s.keys.push_back(
        word_key<R, StressAverage>("stress_average", &R::stress_average,
                                   {{"paper", StressAverage::paper}, {"local", StressAverage::local}},
                                   "paper: (19) divided by n0; local: by the particle's own number density"));
    return s;
  }();
  return schema;
}

const SettingsSchema<OptimizeSettings>& optimize_settings_schema() {
  using O = OptimizeSettings;
  static const SettingsSchema<O> schema = [] {
    SettingsSchema<O> s{"optimize", {}};
    s.include(rule_settings_schema(), &O::rule);
    s.keys.push_back(word_key<O, FinalDesign>(
        "final_design", &O::final_design, {{"best", FinalDesign::best}, {"last", FinalDesign::last}},
        "best: the design of least compliance x mass ratio met at the target; last: the last stage's"));
    s.keys.push_back(
        number_key("max_stages", &O::max_stages, ValueRange::counts(1, 100000), "", "the stage limit"));
    s.keys.push_back(number_key("compliance_tolerance", &O::compliance_tolerance,
                                ValueRange::closed_open(0, 1), "",
                                "the BESO convergence test at the target mass"));
    s.keys.push_back(number_key("stall_stages", &O::stall_stages, ValueRange::counts(1, 100000), "",
                                "final_design = \"best\": stop once the best design has not been bettered "
                                "for this many stages at the target mass"));
    s.keys.push_back(
        number_key("stage_tolerance", &O::stage_tolerance, ValueRange::open(0, 1), "",
                   "the stages' static solves stop here (relative residual); the final design at "
                   "[solver] tolerance"));
    s.keys.push_back(word_key<O, Symmetry>(
        "symmetry", &O::symmetry,
        {{"none", Symmetry::none},
         {"x", Symmetry::x},
         {"y", Symmetry::y},
         {"xy", Symmetry::xy},
         {"z", Symmetry::z},
         {"xz", Symmetry::xz},
         {"yz", Symmetry::yz},
         {"xyz", Symmetry::xyz}},
        "mirror symmetry about the domain's vertical (x), horizontal (y) or both mid-lines; in 3D also "
        "about the mid-plane normal to z (z, xz, yz, xyz)"));
    return s;
  }();
  return schema;
}

void validate(const RuleSettings& rule) { rule_settings_schema().validate(rule); }
void validate(const OptimizeSettings& settings) { optimize_settings_schema().validate(settings); }

std::string word_of(Symmetry symmetry) { return optimize_settings_schema().word("symmetry", int(symmetry)); }

}  // namespace mpstopo
