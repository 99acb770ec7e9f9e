#pragma once

#include <micropolar/particles/kernel.h>
#include <micropolar/particles/random.h>

#include <array>
#include <cstdint>
#include <functional>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace micropolar::particles
{
  /**
   * The thermodynamics of one non-isothermal SDPD particle: its internal
   * energy E(S, V) as a function of its entropy S and volume V = 1/d (d
   * the SPH number density), with temperature T = dE/dS and pressure P =
   * -dE/dV. The heat capacity at constant volume C of the particle is an
   * argument (particles of one system may differ). Two forms:
   * - ideal gas: E = C T, P V = R T, S = C ln(T/T_ref) + R ln(V/V_ref), so
   *   T = T_ref exp(S/C) (V_ref/V)^(R/C);
   * - liquid: E = Phi(V) + C T with the pressure of the isothermal module's
   *   linear equation of state, P = p_b + c^2 (m/V - rho0) = -Phi'(V), and
   *   S = C ln(T/T_ref): the temperature does not change the pressure (no
   *   thermal expansion, so c_p = c_v) and the volume does not change the
   *   temperature.
   */
  struct ThermalEquationOfState
  {
    enum class Type
    {
      ideal_gas,
      liquid
    };
    Type   type                  = Type::ideal_gas;
    double gas_constant          = 1.; ///< R of the ideal gas, per particle
    double reference_temperature = 1.;
    double reference_volume      = 1.; ///< the lattice's volume per particle, spacing^dim
    double mass                  = 1.; ///< of a particle (the liquid's m/V is its mass density)
    double sound_speed           = 10.;
    double reference_density     = 1.; ///< rho0 of the liquid
    double background_pressure   = 0.; ///< p_b of the liquid

    double temperature(double heat_capacity, double entropy, double volume) const;
    double pressure(double heat_capacity, double entropy, double volume) const;
    double energy(double heat_capacity, double entropy, double volume) const;
    /// S(E, V); not finite if E is at or below the energy at zero temperature.
    double entropy(double heat_capacity, double energy, double volume) const;
    /// The part of E that does not depend on S: Phi(V) of the liquid, 0 for the gas.
    double mechanical_energy(double volume) const;
    /// The adiabatic sound speed sqrt((dP/drho)_S) at (C, S, V).
    double sound_speed_at(double heat_capacity, double entropy, double volume) const;
  };

  /// Everything a non-isothermal SDPD state needs: box, fluid, walls, kernel, integration.
  struct ThermalSdpdSettings
  {
    std::array<double, 3>  box_lengths{};
    double                 spacing      = 1.; ///< of the initial lattice
    KernelType             kernel       = KernelType::lucy;
    double                 cutoff_ratio = 3.; ///< kernel cut-off / spacing
    ThermalEquationOfState equation_of_state;
    double                 viscosity    = 1.; ///< shear viscosity eta (zero bulk viscosity)
    double                 conductivity = 1.; ///< thermal conductivity kappa
    /// k_B, the scale of the thermal fluctuations; 0: deterministic
    double boltzmann_constant = 0.;
    /// walls of frozen particles below y = 0 and above y = L_y (a cut-off
    /// thick, at rest) at prescribed temperatures; else periodic in y
    bool          walls                  = false;
    double        lower_wall_temperature = 1.;
    double        upper_wall_temperature = 1.;
    double        time_step              = 1e-3;
    std::uint64_t seed                   = 1;
    unsigned int  threads                = 1;
  };

  /**
   * Non-isothermal SDPD (Espanol and Revenga 2003): particles carry an
   * entropy besides position and momentum. The reversible part is the
   * pressure force of E(S, V) at fixed entropies; the irreversible part
   * exchanges momentum between pairs (viscous force of zero bulk viscosity
   * and its random force, as the isothermal module's, with k_B T replaced
   * by k_B of the pair's harmonic-mean temperature), turns the kinetic
   * energy it dissipates into internal energy, and conducts heat between
   * pairs, 2 kappa F/(d_i d_j) (T_j - T_i), with its random heat flux of
   * variance 4 k_B kappa F/(d_i d_j) T_i T_j dt and the Ito drift that goes
   * with it (doc/sdpd_thermal.md). One step is the exchange step at the
   * current positions (explicit, and exactly energy conserving: the kinetic
   * energy a pair's exchange changes goes into the internal energies) and a
   * velocity-Verlet step of the reversible part. Total energy is then
   * conserved to the Verlet step's second order, and without noise the
   * total entropy never decreases. Every particle sums its own pairs, so a
   * run does not depend on the number of threads.
   */
  template <int dim>
  class ThermalSdpdSystem
  {
  public:
    explicit ThermalSdpdSystem(const ThermalSdpdSettings &settings);

    /**
     * Particles on the lattice, each with the temperature and the heat
     * capacity of the given functions of its position; velocities of
     * @p velocity (zero if empty) plus thermal ones at k_B T_i (zero
     * total momentum) if k_B > 0.
     */
    void initialize_lattice(const std::function<double(const double *)>         &temperature,
                            const std::function<double(const double *)>         &heat_capacity,
                            const std::function<void(const double *, double *)> &velocity = {});

    void step();

    std::uint64_t steps() const { return step_count; }
    double        time() const { return step_count * settings.time_step; }
    unsigned int  n_particles() const { return n_fluid; }

    double temperature(unsigned int i) const { return temperature_of[i]; }
    double particle_heat_capacity(unsigned int i) const { return heat_capacity[i]; }
    double particle_mass() const { return mass; }

    double kinetic_energy() const;
    double internal_energy() const;
    /// Kinetic plus internal energy of the fluid particles.
    double                  total_energy() const { return kinetic_energy() + internal_energy(); }
    double                  total_entropy() const;
    std::array<double, dim> total_momentum() const;
    /// m <|v - v_mean|^2> / (dim k_B) over the fluid particles (k_B > 0).
    double kinetic_temperature() const;
    /// The heat the fluid gave the lower (0) and upper (1) wall since the start.
    double wall_heat(unsigned int wall) const { return wall_heat_sum[wall]; }

    /// The largest stable time step: sound speed, viscous and conduction limits.
    double stable_time_step() const;

    /// Empty if the state is sound; else the step, particle and position
    /// of a non-finite state or a temperature at or below zero.
    std::string instability() const;

    /// The whole dynamic state, bit for bit; load() into a system of the
    /// same settings continues it as if it had not stopped.
    void save(std::ostream &out) const;
    void load(std::istream &in);

    // the state: x[dim * i + d] (fluid particles, then the walls)
    std::vector<double> position, velocity, entropy, density;

  private:
    void   build_pairs();
    void   compute_state();
    void   compute_conservative_forces();
    void   exchange(double dt);
    double wall_temperature(unsigned int j) const;

    ThermalSdpdSettings   settings;
    Kernel<dim>           kernel;
    CounterRandom         random;
    unsigned int          n = 0, n_fluid = 0; // all particles, fluid particles
    double                mass           = 0.;
    double                wall_thickness = 0.;
    std::uint64_t         step_count     = 0;
    std::array<double, 2> wall_heat_sum{};
    std::vector<double>   heat_capacity, temperature_of, pressure_over_d2, conservative_force;
    std::vector<double>   energy_of; // E(S_i, V_i)
    // the neighbours of each fluid particle (both directions, walls too) at
    // pair_start[i] .. pair_start[i + 1]: partner, r_ij, F_ij
    std::vector<unsigned int> partner;
    std::vector<std::size_t>  pair_start;
    std::vector<double>       pair_r, pair_F;
    // cell lists of all particles
    std::array<unsigned int, dim> n_cells{};
    std::array<double, dim>       cell_size{};
    std::vector<unsigned int>     cell_start, cell_particles;
  };
} // namespace micropolar::particles
