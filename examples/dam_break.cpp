// dam_break: the Martin & Moyce (1952) collapse of a water column, a = 57.15 mm wide and 2a high,
// into a dry channel; writes the surge front against time and particle frames.
//
//   dam_break --out out/dam_break            3D (a channel slice, periodic across its width)
//   dam_break --dim 2 --out out/dam_break_2d 2D
//   dam_break --checkpoint-every 500 ...      checkpoints DIR/checkpoint-<step>.ckpt (newest two kept)
//   dam_break --restart DIR/checkpoint-...    continue a run (same options); SIGINT/SIGTERM or
//                                             --stop-after-steps N write a final checkpoint and the
//                                             outputs so far
//
// Output: DIR/front.csv (t_s, front_m, T, Z with T = t sqrt(2 g / a), Z = front / a) and
// DIR/frames/frame_NNNN.vtu with DIR/frames.pvd, and DIR/front.png (scripts/plot_dam_break.py). The sound speed is 20 sqrt(2 g a) (Mach ~ 0.1:
// the weakly-compressible practice for a Froude-scaled flow; see docs/sph.md), Tait, Wendland C2,
// Fourtakas delta-SPH, Adami walls (the scene: awj/cases/dam_break.hpp).
#include <awj/cases/dam_break.hpp>
#include <awj/io/checkpoint_outputs.hpp>
#include <awj/io/cli.hpp>
#include <awj/io/interrupt.hpp>
#include <awj/io/csv.hpp>
#include <awj/io/plot.hpp>
#include <awj/io/progress.hpp>
#include <awj/io/vtk.hpp>
#include <awj/sph.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>
#ifdef _OPENMP
#include <omp.h>
#endif

using namespace awj;

template <int Dim>
int run(const std::filesystem::path& out, int per_a, double T_end, double frame_dT, const io::restart_options& ro) {
  const long long ckpt_every = ro.checkpoint_every;
  const std::string& restart = ro.restart;
  cases::dam_break_run<Dim> scene(per_a);
  auto& sim = scene.solver();
  const real a = scene.a_m, dx = scene.options().dx_m;
#ifdef _OPENMP
  // The solver runs its loops serially below parallel_threshold particles, but the neighbour
  // search forks its own threads: on the shared 2-core machine under load those fork/joins made
  // the default 3D run (5 328 particles) take 421 s on 2 threads against 63 s on 1. Small scenes
  // therefore run on one thread unless OMP_NUM_THREADS says otherwise (same results either way).
  if (sim.size() < static_cast<std::size_t>(cases::dam_break_run<Dim>::solver_type::parallel_threshold) && std::getenv("OMP_NUM_THREADS") == nullptr)
    omp_set_num_threads(1);
#endif

  std::filesystem::create_directories(out / "frames");
  io::csv_table front({"t_s", "front_m", "T", "Z"});
  io::pvd_series pvd;
  const real t_scale = scene.time_scale_per_s();
  const real t_end = T_end / t_scale;
  int frame = 0;
  real next_frame = 0;
  io::progress bar(t_end);
  auto write_frame = [&] {
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04d.vtu", frame++);
    // every particle (fluid and wall, told apart by kind: sph::kind), drawn as spheres of half the
    // particle spacing (neighbours touch)
    std::vector<real> p(sim.pressures().begin(), sim.pressures().end());
    const std::vector<real> radius(sim.size(), 0.5 * dx);
    io::vtk_points<Dim>(sim.positions()).scalar("pressure_Pa", p).vector("velocity_m_s", sim.velocities()).scalar("radius_m", radius)
        .integer("id", sim.ids()).integer("kind", sim.kinds()).save(out / "frames" / name);
    pvd.add(sim.time_s(), std::string("frames/") + name);
  };
  real next_front = 0;
  // checkpoint / restart (docs/reliability.md): the solver's state plus this loop's outputs
  auto checkpoint = [&] {
    io::checkpoint_writer w;
    sim.save(w, "sph");
    w.text("example.front", front.str());
    w.text("example.pvd", pvd.str());
    w.value<int>("example.frame", frame);
    w.value<real>("example.next_frame", next_frame);
    w.value<real>("example.next_front", next_front);
    return w;
  };
  if (!restart.empty()) {
    const io::checkpoint_reader r(restart);
    auto f = io::csv_from_text(r.text("example.front"), r.origin());
    auto p = io::pvd_from_text(r.text("example.pvd"), r.origin());
    const int fr = r.value<int>("example.frame");
    const real nf = r.value<real>("example.next_frame"), nfr = r.value<real>("example.next_front");
    sim.load(r, "sph");
    front = std::move(f), pvd = std::move(p), frame = fr, next_frame = nf, next_front = nfr;
  }
  io::checkpoint_rotation rotation(out);
  io::catch_interrupts();
  while (sim.time_s() < t_end) {
    if (sim.time_s() >= next_front) {
      const real xf = scene.front_m();
      front.row({sim.time_s(), xf, sim.time_s() * t_scale, xf / a});
      next_front += 0.05 / t_scale;
    }
    if (sim.time_s() >= next_frame) {
      write_frame();
      next_frame += frame_dT / t_scale;
    }
    const real dt = sim.step();
    bar.update(sim.time_s(), sim.steps(), dt, std::to_string(sim.size()) + " particles");
    const bool stop = io::interrupt_requested() != 0 || (ro.stop_after_steps > 0 && sim.steps() >= ro.stop_after_steps);
    if ((ckpt_every > 0 && sim.steps() % ckpt_every == 0) || stop) {
      const auto file = rotation.write(checkpoint(), sim.steps());
      if (stop) {
        front.save(out / "front.csv");
        pvd.save(out / "frames.pvd");
        std::printf("dam_break: stopped at step %lld; continue with --restart %s\n", static_cast<long long>(sim.steps()), file.string().c_str());
        return io::interrupt_requested() != 0 ? 130 : 0;  // a signal, or --stop-after-steps
      }
    }
  }
  const real xf = scene.front_m();
  front.row({sim.time_s(), xf, sim.time_s() * t_scale, xf / a});
  write_frame();
  front.save(out / "front.csv");
  pvd.save(out / "frames.pvd");
  io::run_plot_script("scripts/plot_dam_break.py", out.string());  // front.png beside front.csv
  std::printf("dam_break %dD: %zu particles, %lld steps, T = %.3f, Z = %.3f (Martin & Moyce: Z = 4.134 at T = 3.345)\n", Dim,
              sim.size(), static_cast<long long>(sim.steps()), sim.time_s() * t_scale, xf / a);
  return 0;
}

int main(int argc, char** argv) {
  try {
    io::cli args(argc, argv, "dam_break: Martin & Moyce (1952) water column collapse, SPH");
    const auto out = args.text("--out", "out/dam_break", "output folder");
    const int dim = static_cast<int>(args.integer("--dim", 3, "space dimension", 2, 3));
    const int per_a = static_cast<int>(args.integer("--per-a", dim == 2 ? 20 : 12, "particles across the column width a (default 20 in 2D, 12 in 3D)", 8, 200));
    const double T_end = args.number("--T-end", 3.5, "end time T = t sqrt(2 g / a)", 0.01, 20);
    const double frame_dT = args.number("--frame-dT", 0.25, "interval between VTK frames in T", 0.01, 20);
    const io::restart_options ro = io::restart_cli(args);  // --checkpoint-every, --restart, --stop-after-steps
    if (args.finish()) return 0;
    return dim == 2 ? run<2>(out, per_a, T_end, frame_dT, ro) : run<3>(out, per_a, T_end, frame_dT, ro);
  } catch (const awj::error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
