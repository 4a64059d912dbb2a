// Shared pieces of the model commands (kirya, dla, beverloo, dose, demo): reading the model
// options into flightlib parameter structs with messages that name the option, and the table of
// Kirya / Beverloo flow rates and DLA emptying times that `dosekit demo` prints.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dosekit/cli/command.hpp"
#include "dosekit/cli/options.hpp"
#include "dosekit/flight/beverloo.hpp"
#include "dosekit/flight/dla.hpp"
#include "dosekit/flight/kirya.hpp"
#include "dosekit/flight/material.hpp"

namespace dosekit::cli {

/// The options of the flow models, shared by kirya, beverloo, dose and estimate. Each add_*
/// declares its options on a command; the getters check what the options cannot check alone
/// (a required option of the --model chosen, d < a, D > k d, slot length) and throw UsageError.
struct ModelOptions {
  // Kirya
  std::optional<double> mu, a_m;
  double kappa = flight::KiryaParams<double>{}.kappa;
  double k2 = flight::KiryaParams<double>{}.k2;
  // Beverloo
  std::optional<double> D_m;
  double C = flight::BeverlooParams<double>{}.C;
  double k = flight::BeverlooParams<double>{}.k;
  std::string shape = "circle";
  // both
  std::optional<double> d_m, length_m;
  double density_kg_m3 = flight::Material<double>{}.density_kg_m3;
  double porosity = flight::Material<double>{}.porosity;

  std::vector<CLI::Option*> kirya_only, beverloo_only;

  /// --density --porosity.
  void add_material(CLI::App& app);
  /// --mu --a --d [--kappa] [--k2]; `required` makes --mu --a --d required options.
  void add_kirya(CLI::App& app, bool required);
  /// --D [--C] [--k] [--shape]; --d too unless add_kirya added it.
  void add_beverloo(CLI::App& app, bool required);
  /// --length L with `description`.
  void add_length(CLI::App& app, const std::string& description);

  /// Kirya parameters at gravity g; d >= a is refused naming --d and --a.
  [[nodiscard]] flight::KiryaParams<double> kirya(double g_m_s2) const;
  /// Beverloo parameters at gravity g (slot requires --length, others refuse it).
  [[nodiscard]] flight::BeverlooParams<double> beverloo(double g_m_s2) const;
  [[nodiscard]] flight::Material<double> material() const;
  /// Refuses the options of the model not chosen ("--D applies to --model beverloo").
  void refuse_other_model(const std::string& model) const;
};

/// Throws UsageError "<what> (<status>)" for a flightlib error, e.g.
/// "--d must be smaller than --a (out_of_domain)".
[[noreturn]] void model_error(const std::string& what, flight::Status s);

/// The demo's fixed choices (the paper's sandstone simulant, Table 1).
struct DemoSettings {
  double density_kg_m3 = 2900.0;
  double porosity = 0.36;
  double mu = 0.6;          ///< inter-particle friction, Table 1
  double orifice_m = 0.01;  ///< 10 mm square orifice (Kirya a = L, Beverloo square side D)
  double grain_m = 0.001;   ///< d = 1 mm (the DEM's coarse-grained default)
  double C = 0.58;
  double k = 1.5;
  double xi_m = 0.03;                     ///< DLA: layer start height above the slit (m)
  double alpha_rad = 1.0471975511965976;  ///< DLA: throat angle pi/3
  double h_m = 0.001;                     ///< DLA: layer thickness
};

struct BodyRow {
  std::string body;
  double g_m_s2;
  double kirya_Q_m2_s;             ///< per metre of slit
  double kirya_mass_rate_kg_s;     ///< rho_b Q L, L = orifice
  double beverloo_mass_rate_kg_s;  ///< square orifice
  double dla_T_empty_s;            ///< slit = orifice, Q = Kirya Q at this g
};

/// Earth 9.81, Mars 3.71, Moon 1.62 m/s^2.
std::vector<std::pair<std::string, double>> default_bodies();
std::vector<BodyRow> models_table(const DemoSettings& s,
                                  const std::vector<std::pair<std::string, double>>& bodies);
/// {"settings": {...}, "bodies": [{...}, ...]}
Json models_table_json(const DemoSettings& s, const std::vector<BodyRow>& rows);
/// A fixed-width text table with a header naming the settings.
std::string models_table_text(const DemoSettings& s, const std::vector<BodyRow>& rows);

}  // namespace dosekit::cli
