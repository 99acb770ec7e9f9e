#!/usr/bin/env bash
# The executable on bad input: exit code 2, a message that names the
# parameter or file, and no output folder created. Usage: bad_input.sh EXE SRC
set -u
exe=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
passed=0

scene_of() { # base-scene name extra-lines
  cat > "$work/$2.prm" <<PRM
include $src/prm/$1
subsection output
  set directory = $work/out_$2
end
$3
PRM
}
scene() { scene_of micropolar_poiseuille.prm "$@"; }

expect_failure() { # name expected-code pattern
  local out code
  out=$("$exe" "$work/$1.prm" 2>&1)
  code=$?
  if [ "$code" -ne "$2" ]; then
    echo "FAIL $1: exit code $code, expected $2: $out"; failures=$((failures + 1)); return
  fi
  if ! grep -q -- "$3" <<<"$out"; then
    echo "FAIL $1: message does not contain '$3': $out"; failures=$((failures + 1)); return
  fi
  if [ -e "$work/out_$1" ]; then
    echo "FAIL $1: output folder was created"; failures=$((failures + 1)); return
  fi
  echo "ok   $1: $out"
  passed=$((passed + 1))
}

scene unknown_parameter $'subsection material\n  set grain radiuss = 1\nend'
expect_failure unknown_parameter 2 "grain radiuss"
scene negative_radius $'subsection material\n  set grain radius = -0.1\nend'
expect_failure negative_radius 2 "material/grain radius"
scene zero_degree $'subsection discretization\n  set pressure degree = 0\nend'
expect_failure zero_degree 2 "discretization/pressure degree"
scene unknown_law $'subsection material\n  set law = bingham\nend'
expect_failure unknown_law 2 "allowed: newtonian"
scene collisional_without_density $'subsection material\n  set law = collisional\nend'
expect_failure collisional_without_density 2 "momentum balance of the fast regime"
# the mu(I) law (material/law = inertial) and the pressure level of a Couette cell
scene_of inertial_couette.prm inertial_friction_order $'subsection material\n  subsection inertial\n    set limiting friction = 0.3\n  end\nend'
expect_failure inertial_friction_order 2 "material/inertial/limiting friction"
scene_of inertial_couette.prm inertial_dilatancy_order $'subsection material\n  subsection inertial\n    set solid fraction at unit inertial number = 0.7\n  end\nend'
expect_failure inertial_dilatancy_order 2 "material/inertial/solid fraction at unit inertial number"
scene_of inertial_couette.prm inertial_unknown_dilatancy $'subsection material\n  subsection inertial\n    set dilatancy = exponential\n  end\nend'
expect_failure inertial_unknown_dilatancy 2 "allowed: none, linear"
scene_of chute_inertial.prm pressure_level_with_surface $'subsection boundary conditions\n  set pressure level = 2\nend'
expect_failure pressure_level_with_surface 2 "boundary conditions/pressure level"
# the calibration job (set module = calibration)
calibration_of() { # calibration-file particle-scene continuum-scene name extra-lines
  cat > "$work/$4.prm" <<PRM
include $src/prm/$1
subsection calibration
  set particle scene  = $src/prm/$2
  set continuum scene = $src/prm/$3
end
subsection output
  set directory = $work/out_$4
end
$5
PRM
}
calibration() { calibration_of calibrate_grains.prm grains_shear.prm inertial_couette.prm "$@"; }
calibration calibration_missing_scene $'subsection calibration\n  set particle scene = nowhere.prm\nend'
expect_failure calibration_missing_scene 2 "calibration/particle scene.*an existing file"
calibration calibration_closure $'subsection calibration\n  set closure = mu(K)\nend'
expect_failure calibration_closure 2 "calibration/closure.*allowed: mu(I)"
calibration calibration_friction_one_state $'subsection calibration\n  set closure = mu(J)\n  set solid fractions = 0.4\nend'
expect_failure calibration_friction_one_state 2 "calibration/solid fractions.*2 to 100 numbers"
calibration calibration_few_states $'subsection calibration\n  set inertial numbers = 0.1, 0.2, 0.4\nend'
expect_failure calibration_few_states 2 "calibration/inertial numbers.*4 to 100"
calibration calibration_chute_scene $'subsection calibration\n  set particle scene = '"$src"$'/prm/grains_chute.prm\nend'
expect_failure calibration_chute_scene 2 "calibration/particle scene.*scene/job = shear"
calibration calibration_free_surface $'subsection calibration\n  set continuum scene = '"$src"$'/prm/chute_inertial.prm\nend'
expect_failure calibration_free_surface 2 "calibration/continuum scene.*boundary conditions/pressure level"
# the suspension law and the eta_r(phi) calibration job
scene_of suspension_couette.prm suspension_jammed $'subsection material\n  subsection suspension\n    set solid fraction = 0.7\n  end\nend'
expect_failure suspension_jammed 2 "material/suspension/solid fraction.*maximum solid fraction"
calibration calibration_dilatancy_form $'subsection calibration\n  set dilatancy form = quadratic\nend'
expect_failure calibration_dilatancy_form 2 "calibration/dilatancy form.*linear, power"
scene_of inertial_couette.prm inertial_power_exponent $'subsection material\n  subsection inertial\n    set dilatancy = power\n    set dilatancy exponent = 7\n  end\nend'
expect_failure inertial_power_exponent 2 "material/inertial/dilatancy exponent.*0.5 <= alpha <= 4"
calibration calibration_seeds_of_grains $'subsection calibration\n  set seeds per state = 0\nend'
expect_failure calibration_seeds_of_grains 2 "calibration/seeds per state"
suspension_calibration() {
  calibration_of calibrate_suspension.prm sdpd_suspension_shear_2d.prm suspension_couette.prm "$@"
}
suspension_calibration suspension_few_states $'subsection calibration\n  set solid fractions = 0.1, 0.3\nend'
expect_failure suspension_few_states 2 "calibration/solid fractions.*3 to 100"
suspension_calibration suspension_grain_scene $'subsection calibration\n  set particle scene = '"$src"$'/prm/grains_shear.prm\nend'
expect_failure suspension_grain_scene 2 "calibration/particle scene.*an SDPD scene"
suspension_calibration suspension_channel_scene $'subsection calibration\n  set particle scene = '"$src"$'/prm/sdpd_suspension_channel.prm\nend'
expect_failure suspension_channel_scene 2 "calibration/particle scene.*Lees-Edwards shear"
suspension_calibration suspension_grain_cell $'subsection calibration\n  set continuum scene = '"$src"$'/prm/chute_inertial.prm\nend'
expect_failure suspension_grain_cell 2 "calibration/continuum scene"
# mu(J) at imposed particle pressure: the state variable, and a scene of the other kind
pressure_calibration() {
  calibration_of calibrate_suspension_pressure.prm sdpd_suspension_pressure_rough.prm viscous_couette.prm "$@"
}
pressure_calibration pressure_state_variable $'subsection calibration\n  set state variable = solid fractions\nend'
expect_failure pressure_state_variable 2 "calibration/state variable.*solid fraction, particle pressure"
pressure_calibration pressure_one_state $'subsection calibration\n  set particle pressures = 1.2\nend'
expect_failure pressure_one_state 2 "calibration/particle pressures.*4 to 100 numbers.*friction form = full"
pressure_calibration pressure_fraction_scene $'subsection calibration\n  set particle scene = '"$src"$'/prm/sdpd_suspension_frictional.prm\nend'
expect_failure pressure_fraction_scene 2 "calibration/particle scene.*particle pressure/enabled = true"
pressure_calibration pressure_wide_kernel $'subsection calibration\n  set coarse-graining width = 1\nend'
expect_failure pressure_wide_kernel 2 "calibration/coarse-graining width.*at most 0.75 body diameters"
pressure_calibration pressure_sparse_kernel $'subsection calibration\n  set coarse-graining interval = 100\nend'
expect_failure pressure_sparse_kernel 2 "calibration/coarse-graining interval.*at most 68"
calibration calibration_negative_width $'subsection calibration\n  set coarse-graining width = -1\nend'
expect_failure calibration_negative_width 2 "calibration/coarse-graining width"
calibration calibration_friction_form $'subsection calibration\n  set closure = mu(J)\n  set friction form = rising\nend'
expect_failure calibration_friction_form 2 "calibration/friction form.*constant, full"
calibration calibration_full_two_states $'subsection calibration\n  set closure = mu(J)\n  set solid fractions = 0.3, 0.4\n  set friction form = full\nend'
expect_failure calibration_full_two_states 2 "calibration/solid fractions.*4 to 100 numbers.*friction form = full"
calibration calibration_sparse_grains $'subsection calibration\n  set coarse-graining interval = 100000\nend'
expect_failure calibration_sparse_grains 2 "calibration/coarse-graining interval.*2 coarse-grained samples in each"
calibration calibration_fitted_what $'subsection calibration\n  set fitted measures = coarse\nend'
expect_failure calibration_fitted_what 2 "calibration/fitted measures.*particle module, homogenization interface"
calibration calibration_fitted_not_coarse_grained $'subsection calibration\n  set fitted measures = homogenization interface\n  set coarse-graining interval = 0\nend'
expect_failure calibration_fitted_not_coarse_grained 2 "calibration/fitted measures.*set an interval > 0"
# the fluctuation-energy scenes (scene/equations = fluctuation energy)
energy_scene() { scene_of fluctuation_energy_layer.prm "$@"; }
energy_scene energy_frictional $'subsection material\n  set law = frictional\nend'
expect_failure energy_frictional 2 "collisional-fluctuation with scene/equations = fluctuation energy"
energy_scene energy_dense $'subsection material\n  set density = 0.64\nend'
expect_failure energy_dense 2 "material/density"
energy_scene energy_no_level $'subsection fluctuation energy\n  set relaxation rate = 0\n  set prescribed value =\nend'
expect_failure energy_no_level 2 "nothing fixes the level of eps"
energy_scene energy_unknown_id $'subsection fluctuation energy\n  set inflow = 7: 1\nend'
expect_failure energy_unknown_id 2 "fluctuation energy/inflow"
energy_scene energy_two_conditions $'subsection fluctuation energy\n  set inflow = 2: 1\nend'
expect_failure energy_two_conditions 2 "one condition per boundary"
energy_scene energy_negative_kappa $'subsection fluctuation energy\n  set conductivity = -1\nend'
expect_failure energy_negative_kappa 2 "fluctuation energy/conductivity"
energy_scene energy_bad_flow $'subsection fluctuation energy\n  set flow velocity = y\nend'
expect_failure energy_bad_flow 2 "fluctuation energy/flow velocity"
energy_scene energy_study $'subsection scene\n  set job = convergence study\nend\nsubsection verification\n  set exact solution = poiseuille\nend'
expect_failure energy_study 2 "scene/job"
# the fast regime (scene/equations = fast)
fast_scene() { scene_of fast_simple_shear.prm "$@"; }
fast_scene fast_frictional $'subsection material\n  set law = frictional\nend'
expect_failure fast_frictional 2 "collisional or collisional-fluctuation with scene/equations = fast"
fast_scene fast_steady $'subsection time stepping\n  set scheme = steady\nend'
expect_failure fast_steady 2 "the mass of a fast state comes"
fast_scene fast_bad_density $'subsection initial state\n  set density = rho_m*(1 + \nend'
expect_failure fast_bad_density 2 "initial state/density"
scene_of fast_conduction.prm fast_negative_wall_energy $'subsection fluctuation energy\n  set prescribed value = 2: -e0\nend'
expect_failure fast_negative_wall_energy 2 "fluctuation energy/prescribed value"
scene_of fast_conduction.prm fast_bad_inflow $'subsection fluctuation energy\n  set inflow = 3: q*(\nend'
expect_failure fast_bad_inflow 2 "fluctuation energy/inflow"
fast_scene fast_bad_slip $'subsection boundary conditions\n  set velocity = 2: free-slide\nend'
expect_failure fast_bad_slip 2 "free-slip"
fast_scene fast_bad_component $'subsection boundary conditions\n  set imposed velocity component = w\n  set imposed velocity = 1\nend'
expect_failure fast_bad_component 2 "boundary conditions/imposed velocity component"
fast_scene fast_component_without_value $'subsection boundary conditions\n  set imposed velocity component = x\nend'
expect_failure fast_component_without_value 2 "one expression exactly when the imposed velocity component"
fast_scene fast_layer_without_shear $'subsection verification\n  set fast state = dilated layer\nend'
expect_failure fast_layer_without_shear 2 "imposed velocity component = x and an imposed"
fast_scene fast_bad_band $'subsection verification\n  set fast state = chute\n  set fast state band = 0.5, 0.2\nend'
expect_failure fast_bad_band 2 "verification/fast state band"
scene_of fast_simple_shear_fluctuation.prm fast_fluctuation_layer $'subsection verification\n  set fast state = dilated layer\nend'
expect_failure fast_fluctuation_layer 2 "the dilated layer of model.md 4.4 is a state of local equilibrium"
# the dry-grain scenes (set module = grains)
scene_of grains_shear.prm grains_big_step $'subsection time stepping\n  set time step = 1e-3\nend'
expect_failure grains_big_step 2 "time stepping/time step.*steps per contact"
scene_of grains_shear.prm grains_negative_sort_interval $'subsection grains\n  set sort interval = -1\nend'
expect_failure grains_negative_sort_interval 2 "grains/sort interval"
scene_of sdpd_equilibrium.prm sdpd_negative_skin $'subsection particles\n  set neighbour skin = -0.1\nend'
expect_failure sdpd_negative_skin 2 "particles/neighbour skin.*from 0 to 2"
scene_of grains_shear.prm grains_dense_start $'subsection grains\n  set initial solid fraction = 0.7\nend'
expect_failure grains_dense_start 2 "grains/initial solid fraction"
scene_of grains_shear.prm grains_bad_law $'subsection contact\n  set law = hooke\nend'
expect_failure grains_bad_law 2 "contact/law.*linear, hertz"
scene_of grains_shear.prm grains_rate_and_number $'subsection shear\n  set shear rate = 1\nend'
expect_failure grains_rate_and_number 2 "shear/shear rate"
scene_of grains_shear.prm grains_overdamped $'subsection contact\n  set normal damping = 1e4\nend'
expect_failure grains_overdamped 2 "contact/normal damping"
scene_of grains_chute.prm grains_chute_pressure $'subsection shear\n  set pressure = 1\nend'
expect_failure grains_chute_pressure 2 "shear/pressure.*0 with scene/job = chute"
scene_of grains_chute.prm grains_base_coverage $'subsection chute\n  set base coverage = 0.8\nend'
expect_failure grains_base_coverage 2 "chute/base coverage"
scene_of grains_chute.prm grains_bad_base $'subsection chute\n  set base = flat\nend'
expect_failure grains_bad_base 2 "chute/base.*layer, settled"
scene_of grains_chute.prm grains_thick_base $'subsection chute\n  set base = settled\n  set base thickness = 8\nend'
expect_failure grains_thick_base 2 "chute/base thickness.*\\[1, 5\\]"
scene_of grains_chute.prm grains_steep $'subsection chute\n  set angle = 75\nend'
expect_failure grains_steep 2 "chute/angle"
# the suspension with frictional contacts (set module = particles)
scene_of sdpd_suspension_frictional.prm suspension_weightless_bodies $'subsection particles\n  set rigid body density = 0\nend'
expect_failure suspension_weightless_bodies 2 "particles/rigid body density"
scene_of sdpd_suspension_incline.prm incline_base_without_walls $'subsection particles\n  set walls = false\nend'
expect_failure incline_base_without_walls 2 "particles/rough base radius"
scene_of sdpd_suspension_incline.prm incline_base_too_large $'subsection particles\n  set rough base radius = 10\nend'
expect_failure incline_base_too_large 2 "particles/rough base radius"
scene_of sdpd_suspension_incline.prm incline_base_without_contacts $'subsection contact\n  set enabled = false\nend'
expect_failure incline_base_without_contacts 2 "particles/rough base radius"
scene_of sdpd_suspension_incline.prm incline_base_with_holes $'subsection particles\n  set rough base radius = 2.5\n  set rigid body radius = 1.5\nend'
expect_failure incline_base_with_holes 2 "particles/rough base radius"
scene_of sdpd_suspension_incline.prm incline_layer_too_high $'subsection particles\n  set rigid body layer = 44\nend'
expect_failure incline_layer_too_high 2 "particles/rigid body layer"
scene_of sdpd_equilibrium.prm sdpd_gravity_not_a_number $'subsection particles\n  set body force y = down\nend'
expect_failure sdpd_gravity_not_a_number 2 "particles/body force y"
scene_of sdpd_suspension_frictional.prm suspension_big_step $'subsection contact\n  set steps per contact = 20\nend'
expect_failure suspension_big_step 2 "time stepping/time step.*two of the smallest rigid bodies.*contact/steps per contact"
scene_of sdpd_suspension_frictional.prm suspension_unplaceable $'subsection particles\n  set box = 13, 13, 13\n  set rigid body fraction = 0.55\nend'
expect_failure suspension_unplaceable 2 "particles/rigid body fraction.*could not place"
scene_of sdpd_suspension_frictional.prm suspension_list_and_fraction $'subsection particles\n  set rigid bodies = 9, 9, 9, 3\nend'
expect_failure suspension_list_and_fraction 2 "particles/rigid bodies.*empty with particles/rigid body fraction"
scene_of sdpd_suspension_frictional.prm suspension_crowded $'subsection particles\n  set rigid body fraction = 0.6\nend'
expect_failure suspension_crowded 2 "particles/rigid body fraction.*\\[0, 0.55\\]"
scene_of sdpd_suspension_pressure.prm pressure_layer_too_tall $'subsection particle pressure\n  set layer height = 26\nend'
expect_failure pressure_layer_too_tall 2 "particle pressure/layer height.*less two kernel cut-offs (25)"
scene_of sdpd_suspension_pressure.prm pressure_without_contacts $'subsection contact\n  set enabled = false\nend'
expect_failure pressure_without_contacts 2 "particle pressure/enabled.*contact/enabled = true"
scene_of sdpd_suspension_pressure.prm pressure_negative $'subsection particle pressure\n  set pressure = -1\nend'
expect_failure pressure_negative 2 "particle pressure/pressure"
scene_of sdpd_suspension_pressure.prm rough_holes_too_wide $'subsection particle pressure\n  set roughness radius = 5\nend'
expect_failure rough_holes_too_wide 2 "particle pressure/roughness radius.*no hole a body of radius 3 passes through"
scene_of sdpd_suspension_pressure.prm rough_negative $'subsection particle pressure\n  set roughness radius = -1\nend'
expect_failure rough_negative 2 "particle pressure/roughness radius.*0 (flat planes)"
scene_of sdpd_suspension_pressure.prm rough_layer_too_thin $'subsection particle pressure\n  set layer height = 12\n  set roughness radius = 3\nend'
expect_failure rough_layer_too_thin 2 "particle pressure/layer height.*plus two roughness radii (14)"
scene_of sdpd_suspension_pressure.prm pressure_body_outside $'subsection particles\n  set rigid body fraction = 0\n  set rigid bodies = 9, 4, 9, 3\nend'
expect_failure pressure_body_outside 2 "particles/rigid bodies.*inside the layer"
scene_of calibrated_suspension_film.prm film_hydrostatic_without_force $'subsection loads\n  set hydrostatic density = 1\nend'
expect_failure film_hydrostatic_without_force 2 "loads/hydrostatic body force.*dim expressions when loads/hydrostatic density > 0"
scene_of calibrated_suspension_film.prm film_hydrostatic_negative $'subsection loads\n  set hydrostatic density = -1\n  set hydrostatic body force = 0; -1\nend'
expect_failure film_hydrostatic_negative 2 "loads/hydrostatic density.*>= 0"
scene_of chute_fast.prm fast_hydrostatic $'subsection loads\n  set hydrostatic density = 1\n  set hydrostatic body force = 0; -1\nend'
expect_failure fast_hydrostatic 2 "loads/hydrostatic body force.*scene/equations = fast"
scene_of chute_fast.prm chute_too_steep $'subsection loads\n  set function constants = g=1, theta_deg=40, mu=0.5, Te=1, a=0.05, rho0=0.64, rhos=1, pi=3.141592653589793\nend'
expect_failure chute_too_steep 2 "no steady fast state exists"
scene stability_slow_regime $'subsection scene\n  set job = plane shear stability\nend'
expect_failure stability_slow_regime 2 "parameter .scene/job.; allowed: .*unless scene/equations = fast"
scene_of plane_shear_stability.prm stability_wave_numbers $'subsection plane shear stability\n  set wave numbers = 10, 1\nend'
expect_failure stability_wave_numbers 2 "plane shear stability/wave numbers.*increasing numbers > 0"
scene_of plane_shear_stability.prm stability_packed $'subsection material\n  set density = 0.7\nend'
expect_failure stability_packed 2 "material/density.*its close packing density"
scene free_slip_not_plane $'subsection geometry\n  set generator = hyper_ball\n  set generator arguments = 0,0 : 1 : false\n  set global refinements = 1\nend\nsubsection boundary conditions\n  set periodic =\n  set velocity = 0: free-slip\n  set spin =\nend\nsubsection output\n  set profile =\nend'
expect_failure free_slip_not_plane 2 "boundary conditions/velocity: free-slip on boundary id 0 needs a boundary made of faces normal to x, y"
scene slow_imposed $'subsection boundary conditions\n  set imposed spin = 1\nend'
expect_failure slow_imposed 2 "unless scene/equations = fast"
scene unknown_boundary $'subsection boundary conditions\n  set spin = 2: glued\nend'
expect_failure unknown_boundary 2 "no-spin, prescribed, exact, couple-traction-free"
scene missing_mesh $'subsection geometry\n  set mesh source = gmsh\n  set mesh file = missing.msh\nend'
expect_failure missing_mesh 2 "missing.msh"
printf '$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\ngarbage\n' > "$work/broken.msh"
scene broken_mesh $'subsection geometry\n  set mesh source = gmsh\n  set mesh file = broken.msh\nend'
expect_failure broken_mesh 2 "broken.msh"

# the shear-thinning matrix and paramagnetic bodies of the SDPD module
scene_of sdpd_shear_thinning.prm matrix_unknown_model $'subsection matrix\n  set viscosity model = bingham\nend'
expect_failure matrix_unknown_model 2 "newtonian, carreau, cross"
scene_of sdpd_shear_thinning.prm matrix_thickening $'subsection matrix\n  set exponent = 1.5\nend'
expect_failure matrix_thickening 2 "matrix/exponent"
scene_of sdpd_shear_thinning.prm matrix_infinite_above_zero_shear $'subsection matrix\n  set infinite-shear viscosity = 7\nend'
expect_failure matrix_infinite_above_zero_shear 2 "matrix/infinite-shear viscosity"
scene_of sdpd_magnetic_chain.prm magnetic_negative_cutoff $'subsection magnetic\n  set cutoff = -1\nend'
expect_failure magnetic_negative_cutoff 2 "magnetic/cutoff"
scene_of sdpd_magnetic_chain.prm magnetic_zero_field $'subsection magnetic\n  set field = 0\nend'
expect_failure magnetic_zero_field 2 "magnetic/field"
scene_of sdpd_magnetic_particles.prm magnetic_shared_particle $'subsection magnetic\n  set particles = 9.5, 12.5; 9.6, 12.5\nend'
expect_failure magnetic_shared_particle 2 "magnetic/particles"
scene_of sdpd_magnetic_chain.prm magnetic_particles_and_bodies $'subsection magnetic\n  set particles = 5.5, 5.5; 6.5, 5.5\nend'
expect_failure magnetic_particles_and_bodies 2 "magnetic/particles"
scene_of sdpd_magnetic_particles.prm magnetic_particle_radius $'subsection magnetic\n  set particle radius = 1.5\nend'
expect_failure magnetic_particle_radius 2 "magnetic/particle radius"
scene_of sdpd_magnetic_particles.prm magnetic_particle_contact_time $'subsection contact\n  set normal stiffness = 1e4\nend'
expect_failure magnetic_particle_contact_time 2 "two paramagnetic particles"

# non-isothermal SDPD (set module = thermal particles)
scene_of sdpd_thermal_mode.prm thermal_unknown_equation_of_state $'subsection particles\n  set equation of state = van der waals\nend'
expect_failure thermal_unknown_equation_of_state 2 "ideal gas, liquid"
scene_of sdpd_thermal_mode.prm thermal_time_step $'subsection time stepping\n  set time step = 0.5\nend'
expect_failure thermal_time_step 2 "time stepping/time step"
scene_of sdpd_thermal_mode.prm thermal_small_box $'subsection particles\n  set box = 6, 10\nend'
expect_failure thermal_small_box 2 "particles/box"
scene_of sdpd_thermal_mode.prm thermal_unknown_start $'subsection temperature\n  set initial = gaussian\nend'
expect_failure thermal_unknown_start 2 "uniform, mode, two blocks"
scene_of sdpd_thermal_mode.prm thermal_negative_capacity $'subsection particles\n  set heat capacity = -1\nend'
expect_failure thermal_negative_capacity 2 "particles/heat capacity"
# magnetic beads in a Stokes fluid (set module = magnetic beads)
scene_of beads_chain_rotating.prm beads_unknown_mobility $'subsection fluid\n  set mobility = stokesian\nend'
expect_failure beads_unknown_mobility 2 "free draining, rotne prager"
scene_of beads_chain_rotating.prm beads_time_step $'subsection time stepping\n  set time step = 0.5\nend'
expect_failure beads_time_step 2 "time stepping/time step"
scene_of beads_chaining.prm beads_small_region $'subsection beads\n  set region = 5\nend'
expect_failure beads_small_region 2 "beads/region"

out=$("$exe" "$work/no_such_file.prm" 2>&1); code=$?
if [ $code -eq 2 ] && grep -q "no_such_file.prm" <<<"$out"; then passed=$((passed + 1)); echo "ok   missing_file: $out"
else failures=$((failures + 1)); echo "FAIL missing_file: $code $out"; fi

out=$("$exe" --help 2>&1); code=$?
if [ $code -eq 0 ] && grep -q "usage" <<<"$out"; then passed=$((passed + 1)); else failures=$((failures + 1)); echo "FAIL --help"; fi
out=$("$exe" --print-parameters 2>&1); code=$?
if [ $code -eq 0 ] && grep -q "grain radius" <<<"$out" && grep -q "set grain radius *= 0.1" <<<"$out"; then passed=$((passed + 1)); else failures=$((failures + 1)); echo "FAIL --print-parameters"; fi
scene_of fast_couette_fluctuation_3d.prm reuse_preconditioner_not_a_bool $'subsection linear solver\n  set reuse preconditioner = sometimes\nend'
expect_failure reuse_preconditioner_not_a_bool 2 "reuse preconditioner does not match the given pattern: \[Bool\]"
scene_of chute_fast_fluctuation_3d.prm negative_courant_cap $'subsection time stepping\n  set max courant number = -1\nend'
expect_failure negative_courant_cap 2 "time stepping/max courant number.*a number >= 0"

out=$("$exe" --bogus 2>&1); code=$?
if [ $code -eq 2 ]; then passed=$((passed + 1)); else failures=$((failures + 1)); echo "FAIL --bogus: $code"; fi

echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
