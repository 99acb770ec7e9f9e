#pragma once

#include <deal.II/base/function.h>
#include <deal.II/base/function_parser.h>
#include <deal.II/fe/component_mask.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/numerics/data_component_interpretation.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace micropolar
{
  using namespace dealii;

  class Parameters;

  /**
   * What a field is in the balance laws. The assembly, the constraints and
   * the measures ask for fields by their kind, never by a component number:
   * a kind the assembly has no term for is an error, not a spin.
   */
  enum class FieldKind
  {
    velocity,          ///< v, dim components
    spin,              ///< w, 1 component in 2D (about z), 3 in 3D
    pressure,          ///< p, the multiplier of incompressibility
    density,           ///< rho (the fast regime; not assembled in this version)
    fluctuation_energy ///< eps (the fast regime; its own problem, FluctuationEnergyProblem, for
                       ///< now)
  };

  /// The name of @p kind as the output and messages use it.
  std::string field_name(FieldKind kind);

  /**
   * One field of a continuum scene: its kind, number of components,
   * polynomial degree of its continuous Lagrange element, and the block of
   * the linear system it belongs to. A multiplier field (the pressure) has
   * no diagonal block of its own in the system matrix.
   */
  struct FieldDeclaration
  {
    FieldKind    kind;
    unsigned int n_components = 1;
    unsigned int degree       = 1;
    unsigned int block        = 0;
    bool         multiplier   = false;
    /// the unknown is the logarithm of the field (the fast regime's
    /// pressure: positive by construction); named "log_NAME" in the output
    bool logarithmic = false;

    /// The name of the unknown in the output: the field's, or log_ and it.
    std::string unknown_name() const;
  };

  /**
   * The fields a scene declares, in the order of the components of its
   * finite element. Everything that depends on which fields there are is
   * derived from it: the FESystem, the block of every component, the
   * component masks of the constraints, the names and interpretations of
   * the VTU output and the profile columns, and the component ranges of
   * the error norms. A scene without a field has no degrees of freedom,
   * assembly term or output column for it.
   */
  template <int dim>
  class FieldLayout
  {
  public:
    /// Appends a field (components after those declared before it).
    void declare(const FieldDeclaration &field);

    /// The fields of the incompressible micropolar scenes: velocity (Q(k+1)),
    /// spin (Q(k+1), if the scene has it) in block 0, pressure (Qk) in block 1.
    static FieldLayout incompressible_micropolar(const Parameters &prm);

    /// The fields of the fast regime: the same, with the pressure the
    /// unknown of the mass balance (not a multiplier; the density follows
    /// from it through the law's equation of state).
    static FieldLayout fast_micropolar(const Parameters &prm);

    /// The layout of a scene's equations (one of the above).
    static FieldLayout of_scene(const Parameters &prm);

    const std::vector<FieldDeclaration> &fields() const { return declared; }

    bool has(FieldKind kind) const;

    /// The declaration of @p kind; throws if the scene has no such field.
    const FieldDeclaration &field(FieldKind kind) const;

    /// The first component of @p kind; throws if the scene has no such field.
    unsigned int first_component(FieldKind kind) const;

    /// The number of components of @p kind (0 if the scene has no such field).
    unsigned int n_components(FieldKind kind) const;

    unsigned int n_components() const;
    unsigned int n_blocks() const;

    /// The kind of the field component @p c belongs to.
    FieldKind kind_of_component(unsigned int c) const;

    /// The block of every component, for DoFRenumbering::component_wise.
    std::vector<unsigned int> block_of_each_component() const;

    /// True when components @p c and @p d couple in the system matrix
    /// (all pairs but two components of one multiplier field).
    bool couples(unsigned int c, unsigned int d) const;

    /// The FESystem of the declared fields, in their order.
    std::unique_ptr<FESystem<dim>> make_finite_element() const;

    /// The mask of the components of @p kind (all false if there is none).
    ComponentMask mask(FieldKind kind) const;

    /// The mask of the components of every field that is not a multiplier.
    ComponentMask non_multiplier_mask() const;

    /// Names and interpretations of the components for DataOut.
    std::vector<std::string> output_names() const;
    std::vector<DataComponentInterpretation::DataComponentInterpretation>
    output_interpretations() const;

    /// The CSV column of every component: velocity_x, spin (2D) or spin_x, pressure...
    std::vector<std::string> column_names() const;

  private:
    std::vector<FieldDeclaration> declared;
    std::vector<unsigned int>     first; // first component of each declared field
  };

  /**
   * A function with all components of a scene's fields, from parsed
   * expressions (';'-separated, in x, y, z, t and the function constants)
   * for the velocity, the spin and the pressure; a field without an
   * expression (or with an empty one) is zero, a field the layout does not
   * have is left out. It serves the loads, the initial state, the
   * prescribed boundary values and the exact solutions given by
   * expressions. Gradients by difference quotients (FunctionParser).
   */
  template <int dim>
  class FieldExpressions : public Function<dim>
  {
  public:
    /// @p layout must outlive this function.
    FieldExpressions(const FieldLayout<dim>              &layout,
                     const std::string                   &velocity,
                     const std::string                   &spin,
                     const std::map<std::string, double> &constants,
                     const std::string                   &pressure = "");

    void           set_time(double t) override;
    double         value(const Point<dim> &p, unsigned int c) const override;
    Tensor<1, dim> gradient(const Point<dim> &p, unsigned int c) const override;

  private:
    const FieldLayout<dim>                                   &layout;
    std::map<FieldKind, std::unique_ptr<FunctionParser<dim>>> expressions;
  };
} // namespace micropolar
