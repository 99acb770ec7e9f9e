#include <micropolar/coupling/field_average.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace micropolar::coupling
{
  template <int dim>
  FieldAverage<dim>::FieldAverage(const unsigned int n_points)
      : points(n_points)
  {
  }

  template <int dim>
  void FieldAverage<dim>::flatten(const CoarseGrainedFields<dim> &f, double *values)
  {
    unsigned int n = 0;
    values[n++]    = f.density;
    for (unsigned int a = 0; a < dim; ++a)
      values[n++] = f.momentum[a];
    for (unsigned int a = 0; a < dim; ++a)
      values[n++] = f.velocity[a];
    for (unsigned int a = 0; a < dim; ++a)
      for (unsigned int b = 0; b < dim; ++b)
        values[n++] = f.kinetic_stress[a][b];
    for (unsigned int a = 0; a < dim; ++a)
      for (unsigned int b = 0; b < dim; ++b)
        values[n++] = f.contact_stress[a][b];
    values[n++] = f.granular_temperature;
    for (unsigned int a = 0; a < 3; ++a)
      values[n++] = f.spin_density[a];
  }

  template <int dim>
  CoarseGrainedFields<dim> FieldAverage<dim>::unflatten(const double *values)
  {
    CoarseGrainedFields<dim> f;
    unsigned int             n = 0;
    f.density                  = values[n++];
    for (unsigned int a = 0; a < dim; ++a)
      f.momentum[a] = values[n++];
    for (unsigned int a = 0; a < dim; ++a)
      f.velocity[a] = values[n++];
    for (unsigned int a = 0; a < dim; ++a)
      for (unsigned int b = 0; b < dim; ++b)
        f.kinetic_stress[a][b] = values[n++];
    for (unsigned int a = 0; a < dim; ++a)
      for (unsigned int b = 0; b < dim; ++b)
        f.contact_stress[a][b] = values[n++];
    f.granular_temperature = values[n++];
    for (unsigned int a = 0; a < 3; ++a)
      f.spin_density[a] = values[n++];
    return f;
  }

  template <int dim>
  void FieldAverage<dim>::add(const std::vector<CoarseGrainedFields<dim>> &fields)
  {
    if (fields.size() != points)
      throw std::invalid_argument("FieldAverage: a sample of " + std::to_string(fields.size()) +
                                  " points, not " + std::to_string(points));
    std::vector<double> sample(points * n_values);
    for (unsigned int k = 0; k < points; ++k)
      flatten(fields[k], &sample[k * n_values]);
    samples.push_back(std::move(sample));
  }

  template <int dim>
  void FieldAverage<dim>::mean_over(const unsigned int k,
                                    const unsigned int first,
                                    const unsigned int last,
                                    double            *values) const
  {
    for (unsigned int v = 0; v < n_values; ++v)
      values[v] = 0.;
    for (unsigned int s = first; s < last; ++s)
      for (unsigned int v = 0; v < n_values; ++v)
        values[v] += samples[s][k * n_values + v];
    for (unsigned int v = 0; v < n_values; ++v)
      values[v] /= double(last - first);
  }

  template <int dim>
  CoarseGrainedFields<dim> FieldAverage<dim>::mean(const unsigned int k) const
  {
    if (samples.empty())
      throw std::logic_error("FieldAverage: no samples");
    std::array<double, n_values> values;
    mean_over(k, 0, samples.size(), values.data());
    return unflatten(values.data());
  }

  template <int dim>
  CoarseGrainedFields<dim> FieldAverage<dim>::block_mean(const unsigned int k,
                                                         const unsigned int b,
                                                         const unsigned int blocks) const
  {
    const unsigned int length = samples.size() / std::max(blocks, 1u);
    if (blocks == 0 || length == 0 || b >= blocks)
      throw std::invalid_argument("FieldAverage: block " + std::to_string(b) + " of " +
                                  std::to_string(blocks) + " with " +
                                  std::to_string(samples.size()) + " samples");
    std::array<double, n_values> values;
    mean_over(k, b * length, (b + 1) * length, values.data());
    return unflatten(values.data());
  }

  template <int dim>
  CoarseGrainedFields<dim> FieldAverage<dim>::standard_error(const unsigned int k,
                                                             const unsigned int blocks) const
  {
    if (blocks < 2 || blocks > samples.size())
      throw std::invalid_argument("FieldAverage: " + std::to_string(blocks) + " blocks of " +
                                  std::to_string(samples.size()) +
                                  " samples (2 <= blocks <= samples)");
    // two passes: the block means, then their spread about their mean
    const unsigned int                        length = samples.size() / blocks;
    std::vector<std::array<double, n_values>> means(blocks);
    std::array<double, n_values>              mean{}, values{};
    for (unsigned int b = 0; b < blocks; ++b)
      {
        mean_over(k, b * length, (b + 1) * length, means[b].data());
        for (unsigned int v = 0; v < n_values; ++v)
          mean[v] += means[b][v] / blocks;
      }
    for (unsigned int b = 0; b < blocks; ++b)
      for (unsigned int v = 0; v < n_values; ++v)
        values[v] += (means[b][v] - mean[v]) * (means[b][v] - mean[v]);
    for (unsigned int v = 0; v < n_values; ++v)
      values[v] = std::sqrt(values[v] / (blocks - 1.) / blocks);
    return unflatten(values.data());
  }

  template class FieldAverage<2>;
  template class FieldAverage<3>;
} // namespace micropolar::coupling
