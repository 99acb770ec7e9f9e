#include <micropolar/coupling/particle_snapshots.h>

namespace micropolar::coupling
{
  template <int dim>
  ParticleSnapshot<dim> snapshot_of(const particles::GranularSystem<dim> &system)
  {
    ParticleSnapshot<dim> s;
    const unsigned int    n = system.n_grains();
    s.position.resize(n);
    s.velocity.resize(n);
    s.mass             = system.mass;
    s.angular_momentum = std::vector<dealii::Tensor<1, 3>>(n);
    for (unsigned int i = 0; i < n; ++i)
      {
        for (unsigned int d = 0; d < dim; ++d)
          {
            s.position[i][d] = system.position[dim * i + d];
            s.velocity[i][d] = system.velocity[dim * i + d];
          }
        const double inverse = system.inverse_inertia[i];
        for (unsigned int d = 0; d < 3; ++d)
          s.angular_momentum[i][d] = inverse > 0. ? system.spin[i][d] / inverse : 0.;
      }
    system.for_each_contact_force([&](const unsigned int             i,
                                      const unsigned int             j,
                                      const particles::Vector3      &r,
                                      const particles::ContactForce &f) {
      typename ParticleSnapshot<dim>::Contact c;
      c.i = i, c.j = j;
      for (unsigned int d = 0; d < dim; ++d)
        c.branch[d] = r[d], c.force[d] = f.force[d];
      for (unsigned int d = 0; d < 3; ++d)
        c.torque_i[d] = f.torque_i[d], c.torque_j[d] = f.torque_j[d];
      s.contacts.push_back(c);
    });
    const auto &settings = system.get_settings();
    for (unsigned int d = 0; d < dim; ++d)
      {
        s.box[d]      = system.box()[d];
        s.periodic[d] = d != 1 || settings.periodic_y;
      }
    if (settings.periodic_y)
      {
        s.shear_offset  = system.shear_offset();
        s.velocity_jump = settings.shear_rate * system.box()[1];
      }
    return s;
  }

  template ParticleSnapshot<2> snapshot_of(const particles::GranularSystem<2> &);
  template ParticleSnapshot<3> snapshot_of(const particles::GranularSystem<3> &);
} // namespace micropolar::coupling
