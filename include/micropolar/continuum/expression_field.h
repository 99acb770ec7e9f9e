#pragma once

#include <deal.II/base/function_parser.h>

#include <micropolar/core/parameter_file.h>

#include <map>
#include <memory>
#include <string>

namespace micropolar
{
  using namespace dealii;

  /**
   * A field given by an expression of the parameter file (';'-separated
   * components in x, y, z, t and the function constants), or null when
   * @p expression is empty (the zero field). Gradients by fourth-order
   * differences with step 1e-4 (exact to round-off, about 1e-12, for the
   * polynomial flows of the scenes).
   */
  template <int dim>
  std::unique_ptr<FunctionParser<dim>>
  make_expression_field(const std::string                   &expression,
                        const unsigned int                   n_components,
                        const std::map<std::string, double> &constants)
  {
    const auto parts = split_list(expression, ';');
    if (parts.empty())
      return nullptr;
    auto f = std::make_unique<FunctionParser<dim>>(n_components, 0., 1e-4);
    f->initialize(FunctionParser<dim>::default_variable_names() + ",t", parts, constants, true);
    f->set_formula(AutoDerivativeFunction<dim>::FourthOrder);
    return f;
  }
} // namespace micropolar
