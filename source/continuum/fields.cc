#include <deal.II/fe/fe_q.h>

#include <micropolar/continuum/constitutive_law.h>
#include <micropolar/continuum/fields.h>
#include <micropolar/continuum/parameters.h>
#include <micropolar/core/parameter_file.h>

#include <stdexcept>

namespace micropolar
{
  std::string FieldDeclaration::unknown_name() const
  {
    return (logarithmic ? "log_" : "") + field_name(kind);
  }

  std::string field_name(const FieldKind kind)
  {
    switch (kind)
      {
        case FieldKind::velocity:
          return "velocity";
        case FieldKind::spin:
          return "spin";
        case FieldKind::pressure:
          return "pressure";
        case FieldKind::density:
          return "density";
        case FieldKind::fluctuation_energy:
          return "fluctuation_energy";
      }
    return "unknown";
  }

  template <int dim>
  void FieldLayout<dim>::declare(const FieldDeclaration &field)
  {
    if (has(field.kind))
      throw std::logic_error("the field " + field_name(field.kind) + " is declared twice");
    first.push_back(n_components());
    declared.push_back(field);
  }

  namespace
  {
    /// Velocity Q(k+1), spin Q(k+1) (if the scene has it) in block 0, and
    /// the pressure Qk in block 1, a multiplier or (as its logarithm) an unknown of its own.
    template <int dim>
    FieldLayout<dim> micropolar_fields(const Parameters &prm, const bool incompressible)
    {
      FieldLayout<dim>   layout;
      const unsigned int k = prm.pressure_degree;
      layout.declare({FieldKind::velocity, dim, k + 1, 0, false});
      if (prm.n_spin_components() > 0)
        layout.declare({FieldKind::spin, prm.n_spin_components(), k + 1, 0, false});
      // incompressible: the multiplier; fast: ln p, the unknown of the mass balance
      layout.declare({FieldKind::pressure, 1, k, 1, incompressible, !incompressible});
      return layout;
    }
  } // namespace

  template <int dim>
  FieldLayout<dim> FieldLayout<dim>::incompressible_micropolar(const Parameters &prm)
  {
    return micropolar_fields<dim>(prm, true);
  }

  template <int dim>
  FieldLayout<dim> FieldLayout<dim>::fast_micropolar(const Parameters &prm)
  {
    // the pressure has an equation of its own (the mass balance), and is
    // positive: its logarithm is the unknown; so is the fluctuation energy
    // of the law that carries it (the energy balance), in block 2
    FieldLayout<dim> layout = micropolar_fields<dim>(prm, false);
    if (prm.law && prm.law->has_fluctuation_energy())
      layout.declare({FieldKind::fluctuation_energy, 1, prm.energy_degree, 2, false, true});
    return layout;
  }

  template <int dim>
  FieldLayout<dim> FieldLayout<dim>::of_scene(const Parameters &prm)
  {
    return prm.equations == Equations::fast_flow ? fast_micropolar(prm)
                                                 : incompressible_micropolar(prm);
  }

  template <int dim>
  bool FieldLayout<dim>::has(const FieldKind kind) const
  {
    for (const auto &f : declared)
      if (f.kind == kind)
        return true;
    return false;
  }

  template <int dim>
  const FieldDeclaration &FieldLayout<dim>::field(const FieldKind kind) const
  {
    for (const auto &f : declared)
      if (f.kind == kind)
        return f;
    throw std::logic_error("the scene has no " + field_name(kind) + " field");
  }

  template <int dim>
  unsigned int FieldLayout<dim>::first_component(const FieldKind kind) const
  {
    for (unsigned int i = 0; i < declared.size(); ++i)
      if (declared[i].kind == kind)
        return first[i];
    throw std::logic_error("the scene has no " + field_name(kind) + " field");
  }

  template <int dim>
  unsigned int FieldLayout<dim>::n_components(const FieldKind kind) const
  {
    return has(kind) ? field(kind).n_components : 0;
  }

  template <int dim>
  unsigned int FieldLayout<dim>::n_components() const
  {
    unsigned int n = 0;
    for (const auto &f : declared)
      n += f.n_components;
    return n;
  }

  template <int dim>
  unsigned int FieldLayout<dim>::n_blocks() const
  {
    unsigned int n = 0;
    for (const auto &f : declared)
      n = std::max(n, f.block + 1);
    return n;
  }

  template <int dim>
  FieldKind FieldLayout<dim>::kind_of_component(const unsigned int c) const
  {
    for (unsigned int i = 0; i < declared.size(); ++i)
      if (c >= first[i] && c < first[i] + declared[i].n_components)
        return declared[i].kind;
    throw std::logic_error("component " + std::to_string(c) + " belongs to no field");
  }

  template <int dim>
  std::vector<unsigned int> FieldLayout<dim>::block_of_each_component() const
  {
    std::vector<unsigned int> blocks;
    for (const auto &f : declared)
      blocks.insert(blocks.end(), f.n_components, f.block);
    return blocks;
  }

  template <int dim>
  bool FieldLayout<dim>::couples(const unsigned int c, const unsigned int d) const
  {
    const FieldKind kc = kind_of_component(c), kd = kind_of_component(d);
    return !(kc == kd && field(kc).multiplier);
  }

  template <int dim>
  std::unique_ptr<FESystem<dim>> FieldLayout<dim>::make_finite_element() const
  {
    std::vector<const FiniteElement<dim> *> elements;
    std::vector<unsigned int>               multiplicities;
    std::vector<std::unique_ptr<FE_Q<dim>>> storage;
    for (const auto &f : declared)
      {
        storage.push_back(std::make_unique<FE_Q<dim>>(f.degree));
        elements.push_back(storage.back().get());
        multiplicities.push_back(f.n_components);
      }
    return std::make_unique<FESystem<dim>>(elements, multiplicities);
  }

  template <int dim>
  ComponentMask FieldLayout<dim>::mask(const FieldKind kind) const
  {
    ComponentMask m(n_components(), false);
    if (has(kind))
      for (unsigned int c = 0; c < field(kind).n_components; ++c)
        m.set(first_component(kind) + c, true);
    return m;
  }

  template <int dim>
  ComponentMask FieldLayout<dim>::non_multiplier_mask() const
  {
    ComponentMask m(n_components(), false);
    for (unsigned int i = 0; i < declared.size(); ++i)
      if (!declared[i].multiplier)
        for (unsigned int c = 0; c < declared[i].n_components; ++c)
          m.set(first[i] + c, true);
    return m;
  }

  template <int dim>
  std::vector<std::string> FieldLayout<dim>::output_names() const
  {
    std::vector<std::string> names;
    for (const auto &f : declared)
      names.insert(names.end(), f.n_components, f.unknown_name());
    return names;
  }

  template <int dim>
  std::vector<DataComponentInterpretation::DataComponentInterpretation>
  FieldLayout<dim>::output_interpretations() const
  {
    std::vector<DataComponentInterpretation::DataComponentInterpretation> kinds;
    for (const auto &f : declared)
      kinds.insert(kinds.end(),
                   f.n_components,
                   f.n_components == 1 ? DataComponentInterpretation::component_is_scalar
                                       : DataComponentInterpretation::component_is_part_of_vector);
    return kinds;
  }

  template <int dim>
  std::vector<std::string> FieldLayout<dim>::column_names() const
  {
    std::vector<std::string> names;
    for (const auto &f : declared)
      for (unsigned int c = 0; c < f.n_components; ++c)
        names.push_back(f.n_components == 1 ? f.unknown_name() : f.unknown_name() + "_" + "xyz"[c]);
    return names;
  }

  template <int dim>
  FieldExpressions<dim>::FieldExpressions(const FieldLayout<dim>              &layout,
                                          const std::string                   &velocity,
                                          const std::string                   &spin,
                                          const std::map<std::string, double> &constants,
                                          const std::string                   &pressure)
      : Function<dim>(layout.n_components())
      , layout(layout)
  {
    const std::string variables = FunctionParser<dim>::default_variable_names() + ",t";
    for (const auto &[kind, text] :
         {std::pair<FieldKind, std::string>{FieldKind::velocity, velocity},
          {FieldKind::spin, spin},
          {FieldKind::pressure, pressure}})
      {
        if (!layout.has(kind))
          continue;
        const unsigned int n     = layout.n_components(kind);
        auto               parts = split_list(text, ';');
        if (parts.empty())
          parts.assign(n, "0"); // empty: the zero field
        auto parser = std::make_unique<FunctionParser<dim>>(n);
        parser->initialize(variables, parts, constants, true);
        expressions[kind] = std::move(parser);
      }
  }

  template <int dim>
  void FieldExpressions<dim>::set_time(const double t)
  {
    Function<dim>::set_time(t);
    for (auto &[kind, parser] : expressions)
      parser->set_time(t);
  }

  template <int dim>
  double FieldExpressions<dim>::value(const Point<dim> &p, const unsigned int c) const
  {
    const FieldKind kind = layout.kind_of_component(c);
    const auto      it   = expressions.find(kind);
    return it == expressions.end() ? 0. : it->second->value(p, c - layout.first_component(kind));
  }

  template <int dim>
  Tensor<1, dim> FieldExpressions<dim>::gradient(const Point<dim> &p, const unsigned int c) const
  {
    const FieldKind kind = layout.kind_of_component(c);
    const auto      it   = expressions.find(kind);
    return it == expressions.end() ? Tensor<1, dim>()
                                   : it->second->gradient(p, c - layout.first_component(kind));
  }

  template class FieldLayout<2>;
  template class FieldLayout<3>;
  template class FieldExpressions<2>;
  template class FieldExpressions<3>;
} // namespace micropolar
