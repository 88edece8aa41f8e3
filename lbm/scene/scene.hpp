/// \brief A scene: what a case describes in SI (a drum, an incline, a column collapse, a dam
/// break, a tank) turned into a lattice set-up: the discretisation, the box, the walls, gravity,
/// the rheology in lattice units, and the initial liquid. build_scene() validates the case's
/// values against each other (a value that cannot give a stable or accurate run is refused with
/// its file:line:column and the fix) and only the cells the scene needs are allocated.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "lbm/case/case.hpp"
#include "lbm/rheology/mu_i.hpp"
#include "lbm/rheology/mu_i_regularised.hpp"
#include "lbm/rheology/newtonian.hpp"
#include "lbm/solver/colour_gradient_setup.hpp"
#include "lbm/solver/solver_setup.hpp"
#include "lbm/units/discretisation.hpp"

namespace lbm {

/// The material's law (material.model): the free-surface solver is built for one of them.
using Law = std::variant<Newtonian, MuI, MuIRegularised>;

enum class SceneKind { kDrum, kIncline, kColumnCollapse, kDamBreak, kTank };

/// ambient.model = "colour_gradient" (drum only): the grains are colour R, the ambient fluid
/// colour B, both resolved (run/colour_gradient_run.cpp). Lattice densities: the fluid 1, the
/// grains' bulk the density ratio.
struct ColourGradientDrum {
  ColourGradientSetup setup;
  double density_ratio = 1;      ///< phi rho_p / ambient.rho
  double fill_level = 0;         ///< height of the flat bed at rest (lattice y)
  double heavy_mach = 0;         ///< the largest expected speed against the grains' own sound speed
  double heavy_compression = 0;  ///< 3 gamma g_lat H: the grains' hydrostatic density variation
};

/// A drum (scene.kind = "drum"), lattice units.
struct DrumScene {
  Vec3 centre = Vec3::Zero();  ///< the axis
  double radius = 0;
  double omega = 0;                          ///< angular velocity
  std::optional<ColourGradientDrum> colour;  ///< a resolved ambient fluid
};

/// An inclined plane (scene.kind = "incline").
struct InclineScene {
  double theta = 0;  ///< slope, rad
};

/// A box (column collapse, dam break, tank), lattice units.
struct BoxScene {
  double back_wall_x = 0.5;  ///< plane of the back wall, or the symmetry plane
  bool symmetric = false;    ///< mirrored column: figures count one half
  double floor_y = 0.5;      ///< plane of the floor
};

/// What a scene kind adds to the common set-up.
using Shape = std::variant<DrumScene, InclineScene, BoxScene>;

struct Scene {
  SceneKind kind = SceneKind::kDrum;
  std::string kind_name;
  Discretisation disc;
  SolverSetup setup;  ///< grid, walls, gravity and bounds in lattice units
  std::function<LiquidState(int, int, int)> initial;
  Law law;                   ///< material.model, in lattice units
  InertialRange well_posed;  ///< the I range a grain law is well posed in
  /// A grain law (mu(I), plain or regularised), not a Newtonian fluid.
  bool mu_i() const { return !std::holds_alternative<Newtonian>(law); }
  /// The Jop-Forterre-Pouliquen parameters of a grain law (the regularised law's upper branch),
  /// with its grain diameter and density: the inertial number of the outputs, the colour-gradient grains.
  MuI mu_i_params() const;
  bool single_precision = false;

  /// The kind's own geometry (lattice coordinates, cell centres at integers).
  Shape shape;
  double spin_up_steps = 0;  ///< ramp of the walls' speed
  double ref_length = 0;     ///< the length resolved by numerics.cells_across (cells)
  double height = 0;         ///< the hydrostatic height of the scene (cells)

  const DrumScene& drum() const { return std::get<DrumScene>(shape); }
  DrumScene& drum() { return std::get<DrumScene>(shape); }
  const InclineScene& incline() const { return std::get<InclineScene>(shape); }
  InclineScene& incline() { return std::get<InclineScene>(shape); }
  const BoxScene& box() const { return std::get<BoxScene>(shape); }
  BoxScene& box() { return std::get<BoxScene>(shape); }
  /// The walls' angular velocity: the drum's, 0 for the other scenes.
  double omega() const {
    const DrumScene* d = std::get_if<DrumScene>(&shape);
    return d ? d->omega : 0.0;
  }
  /// A drum with its grains in a resolved fluid (ambient.model = "colour_gradient").
  bool colour_gradient() const {
    const DrumScene* d = std::get_if<DrumScene>(&shape);
    return d && d->colour;
  }
  const ColourGradientDrum& colour() const { return *drum().colour; }
  ColourGradientDrum& colour() { return *drum().colour; }

  long steps = 0;           ///< run.end_time in steps
  long output_every = 1;    ///< run.output_interval in steps
  double output_steps = 1;  ///< run.output_interval in steps, unrounded: output k is at the step nearest k times it
  double mass_drift_max = 1e-8;
  double froude = -1;               ///< drum: omega^2 R / g
  double nu_max_requested_lat = 0;  ///< material.nu_max in lattice units (before the tau_max cap)

  /// Lattice values of the resolved case ([derived] of case.resolved.toml).
  std::vector<std::pair<std::string, std::string>> derived;
  /// Lines of the start-up table beyond the discretisation.
  std::string description;
};

/// Builds the scene of a validated case; throws CaseError for inconsistent values.
Scene build_scene(const Case& c);

/// The initial state of a colour-gradient drum (ambient.model = "colour_gradient"), at global
/// cell coordinates: a flat bed of grains below fill_level and the fluid above, in hydrostatic
/// balance (the fluid's pressure 1/3 at the top of the box); the interface a tanh of width 2
/// cells, the recolouring's own.
std::function<ColourCell(int, int, int)> colour_gradient_initial(const Scene& sc);

/// Fill height (from the bottom of the disc) of a flat bed that fills `fraction` of a disc of
/// radius R: the circular segment's area is fraction * pi R^2.
double segment_height(double fraction, double R);

}  // namespace lbm
