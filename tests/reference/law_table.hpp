#pragma once
// The contact laws the reference tests run, one row each: a name and the [contact] section of a
// case file. A new law is a new row. `now`: the config accepts the row today (a parse error is
// then a failure); rows with now = false are pending until the config accepts their keys (the
// tests skip them with the reason, and run them by themselves once parse_config takes them).
namespace granwave::reference {

struct LawRow {
  const char* name;
  const char* contact;
  bool now;
};

// k = 1e5 N/m and 1 mm spheres of 2000 kg/m^3 (the defaults): critical damping 2 sqrt(k m_red)
// is 1.3 kg/s; 0.3 kg/s damps noticeably at the hot state's speeds (0.1 m/s: 0.03 N against
// k delta = 0.1 N). k_t and mu make the random initial histories (up to twice the Coulomb
// limit) stick at some contacts and slide at others.
inline const LawRow kLaws[] = {
    {"linear", "[contact]\nstiffness = 1e5\n", true},
    {"linear_damped", "[contact]\nstiffness = 1e5\ndamping = 0.3\n", true},
    {"linear_tangential_friction", "[contact]\nstiffness = 1e5\ntangential_stiffness = 8e4\nfriction = 0.4\n", true},
    {"linear_damped_tangential_friction",
     "[contact]\nstiffness = 1e5\ndamping = 0.3\ntangential_stiffness = 8e4\nfriction = 0.4\n", true},
    // the contact-law issue's laws (config keys model, youngs_modulus, poisson_ratio, restitution,
    // tangential, rolling_*)
    {"hertz", "[contact]\nmodel = \"hertz\"\nyoungs_modulus = 1e9\npoisson_ratio = 0.25\n", true},
    {"hertz_restitution",
     "[contact]\nmodel = \"hertz\"\nyoungs_modulus = 1e9\npoisson_ratio = 0.25\nrestitution = 0.8\n", true},
    {"hertz_mindlin_friction",
     "[contact]\nmodel = \"hertz\"\nyoungs_modulus = 1e9\npoisson_ratio = 0.25\ntangential = \"mindlin\"\nfriction = 0.4\n",
     true},
    // the same with a dashpot: Hertz + Mindlin on the generic kernel (undamped, the law above
    // has a vector kernel of its own in AVX-512 builds)
    {"hertz_restitution_mindlin_friction",
     "[contact]\nmodel = \"hertz\"\nyoungs_modulus = 1e9\npoisson_ratio = 0.25\nrestitution = 0.8\n"
     "tangential = \"mindlin\"\nfriction = 0.4\n",
     true},
    {"linear_restitution_tangential",
     "[contact]\nstiffness = 1e5\nrestitution = 0.8\ntangential = \"linear\"\ntangential_stiffness = 8e4\nfriction = 0.4\n",
     true},
    {"linear_tangential_rolling",
     "[contact]\nstiffness = 1e5\ntangential = \"linear\"\ntangential_stiffness = 8e4\nfriction = 0.4\n"
     "rolling_stiffness = 4e4\nrolling_damping = 0.05\nrolling_friction = 0.1\n",
     true},
};

}  // namespace granwave::reference
