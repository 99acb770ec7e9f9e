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

  template <int dim>
  ParticleSnapshot<dim> snapshot_of(const particles::SdpdSystem<dim> &system,
                                    const SdpdStressPart              part)
  {
    ParticleSnapshot<dim>     s;
    const unsigned int        n = system.n_particles();
    std::vector<unsigned int> index(n); // snapshot particle of each SDPD particle
    unsigned int              free = 0;
    for (unsigned int i = 0; i < n; ++i)
      if (system.body_of_particle(i) < 0)
        index[i] = free++;
    for (unsigned int i = 0; i < n; ++i)
      if (system.body_of_particle(i) >= 0)
        index[i] = free + system.body_of_particle(i);
    const unsigned int count = free + system.n_bodies();
    s.position.resize(count);
    s.velocity.resize(count);
    s.mass.assign(count, system.particle_mass());
    s.angular_momentum = std::vector<dealii::Tensor<1, 3>>(count);
    for (unsigned int i = 0; i < n; ++i)
      if (system.body_of_particle(i) < 0)
        for (unsigned int d = 0; d < dim; ++d)
          {
            s.position[index[i]][d] = system.position[dim * i + d];
            s.velocity[index[i]][d] = system.velocity[dim * i + d];
          }
    for (unsigned int b = 0; b < system.n_bodies(); ++b)
      {
        const auto &body = system.body(b);
        s.mass[free + b] = body.mass;
        for (unsigned int d = 0; d < dim; ++d)
          {
            s.position[free + b][d] = body.centre[d];
            s.velocity[free + b][d] = body.velocity[d];
          }
        for (unsigned int d = 0; d < 3; ++d)
          s.angular_momentum[free + b][d] = body.angular_momentum[d];
      }
    using Contact = typename ParticleSnapshot<dim>::Contact;
    if (part == SdpdStressPart::fluid || part == SdpdStressPart::all)
      system.for_each_pair_force([&](const unsigned int i,
                                     const unsigned int j,
                                     const double      *branch,
                                     const double      *force,
                                     const double      *arm_i,
                                     const double      *arm_j) {
        Contact c;
        c.i = index[i], c.j = index[j];
        for (unsigned int d = 0; d < dim; ++d)
          c.branch[d] = branch[d], c.force[d] = force[d];
        // the torques about the bodies' centres (zero for a fluid particle)
        dealii::Tensor<1, 3> a, b, f;
        for (unsigned int d = 0; d < dim; ++d)
          a[d] = arm_i[d], b[d] = arm_j[d], f[d] = force[d];
        c.torque_i = dealii::cross_product_3d(a, f);
        c.torque_j = -dealii::cross_product_3d(b, f);
        s.contacts.push_back(c);
      });
    const auto add_bodies = [&](const std::vector<particles::BodyPairForce> &pairs) {
      for (const auto &p : pairs)
        {
          Contact c;
          c.i = free + p.a, c.j = free + p.b;
          for (unsigned int d = 0; d < dim; ++d)
            c.branch[d] = p.branch[d], c.force[d] = p.force[d];
          for (unsigned int d = 0; d < 3; ++d)
            c.torque_i[d] = p.torque_a[d], c.torque_j[d] = p.torque_b[d];
          s.contacts.push_back(c);
        }
    };
    if (part == SdpdStressPart::lubrication || part == SdpdStressPart::all)
      add_bodies(system.lubrication_pair_forces());
    if (part == SdpdStressPart::contacts || part == SdpdStressPart::all)
      add_bodies(system.contact_pair_forces());
    const auto &settings = system.get_settings();
    for (unsigned int d = 0; d < dim; ++d)
      {
        s.box[d]      = settings.box_lengths[d];
        s.periodic[d] = d != 1 || !settings.walls;
      }
    if (!settings.walls)
      {
        s.shear_offset  = system.shear_offset();
        s.velocity_jump = settings.shear_rate * settings.box_lengths[1];
      }
    return s;
  }

  template ParticleSnapshot<2> snapshot_of(const particles::GranularSystem<2> &);
  template ParticleSnapshot<3> snapshot_of(const particles::GranularSystem<3> &);
  template ParticleSnapshot<2> snapshot_of(const particles::SdpdSystem<2> &, SdpdStressPart);
  template ParticleSnapshot<3> snapshot_of(const particles::SdpdSystem<3> &, SdpdStressPart);
} // namespace micropolar::coupling
