// Every threshold of the png1 tracer, with what it means and why it has its value. The
// algorithm they tune is docs/mathematics.md §4; the defaults are the values the tests, the
// benchmarks and the robustness runs were measured with (§4.4, §6.3), so changing one changes
// results.
#pragma once

#include <cstddef>

namespace geotrace::png1 {

struct Tuning {
  // --- Barycentric tolerances (§4.2(i), moving across patches) ---------------------------------
  // A coordinate above -inside counts as inside the face (and is clamped to 0): a move that ends
  // on an edge leaves round-off of ~1e-16, a real exit is far larger.
  double inside = 1e-12;
  // An exit point whose other two coordinates are both at most this is at the face's corner: the
  // move passes through that vertex into its fan.
  double vertex = 1e-10;
  // At a boundary vertex, a direction whose best wedge score (min(alpha, beta) / (|alpha| + |beta|))
  // is below -wedge leaves the mesh; inside, gaps between wedges this small are round-off.
  double wedge = 1e-9;

  // --- The first guess of a section (§4.2(i)) --------------------------------------------------
  // Chart hops toward the prediction before the guess is instead the walk along t: hops that do
  // not settle in a face cycle around a vertex, or to and fro across an edge whose two tangent
  // planes both send the aim across it.
  int guess_hops = 64;
  // The prediction's bend term held to this fraction of the chord: where |k_n| c > 1/2 the
  // prediction is no better than first order, and a curvature spike at a vertex must not aim
  // the guess off the surface.
  double bend_fraction = 0.25;

  // --- Newton in patch parameters (§4.2(i)) ----------------------------------------------------
  int newton_iterations = 100;
  // Converged to round-off: |F1| <= plane_residual (|x| + c) and |F2| <= distance_residual (|x| + c) c;
  // coordinates of size |x| carry errors of ~1e-16 |x|.
  double plane_residual = 1e-14;
  double distance_residual = 4e-15;
  // Damping: an iteration moves at most this far in barycentrics (|du| + |dv|), half a face.
  double newton_move = 0.5;
  // A correction smaller than this (|du| + |dv|) that stays in the face is taken without
  // evaluating again: Newton converges quadratically, so the residual is then far below round-off.
  double settled_move = 1e-9;
  // Pushed against the boundary this many times in a row (or not moved at all): the plane
  // leaves the mesh there.
  int boundary_pushes = 2;
  // More crossings than this recorded by one solve: the iterates wander, the solve fails.
  std::size_t crossings = 256;
  // The branch check: a solution farther than this fraction of the chord from the prediction is
  // on another branch of the plane's section (a fold of M-hat, the far side of a thin tube or
  // wing) or the step is far too long for the curvature there.
  double branch_radius = 0.5;
  // Sliding a boundary point along its edge into the plane: a 1D Newton iteration of at most
  // this many steps, stopped when the edge parameter moves by less than slide_tolerance.
  int slide_iterations = 30;
  double slide_tolerance = 1e-15;

  // --- The step's length and its checks (§4.2(i), §4.4) ---------------------------------------
  // The chord of a step of arc length d is d (1 - min(k_n^2 d^2 / 24, chord_shortening)): the
  // circle's series, capped where k_n d > 2.4, a bend far tighter than the step (whose checks
  // then halve it).
  double chord_shortening = 0.25;
  // The transported tangent must lie within 60 degrees of the section's own tangent at the end
  // (cos 60 degrees): where the normal turns sharply inside the step the RK4 stages see only
  // parts of it, their normal components stop cancelling and the tangent can come out turned back.
  double tangent_turn_cos = 0.5;
  // The normal may turn by at most 120 degrees over a step (cos 120 degrees, signed across twisted
  // edges): more, and the section's point is on another sheet within the chord (the far side of a
  // wing thinner than the step) or the bend or crease is too sharp for the step.
  double normal_turn_cos = -0.5;
  // A step that fails its checks is halved this many times (delta ... delta / 32), each try with
  // the branch check, then tried once more at the shortest length without it (a genuine bend
  // tighter than delta / 32 turns the chord away from the prediction).
  int halvings = 5;
  // The fallback walk (no section found at any length): the path ends degenerate when it covers
  // less than this fraction of the step.
  double walk_fraction = 1e-9;
  // The walk takes at most this many chart hops.
  int walk_hops = 256;
  // A hop whose chord on M-hat exceeds this multiple of the length left is cut, by at most
  // walk_cut_iterations bisections of its chart displacement, to a chord between 1 / walk_overshoot
  // of that length and the length itself; a walk makes at most walk_cuts cuts (§4.4).
  double walk_overshoot = 1.5;
  int walk_cut_iterations = 16;
  int walk_cuts = 8;

  // --- The seed paper's adaptive step (§4.3) --------------------------------------------------
  // tol = adaptive_tolerance h (h / 2^6, the paper's value); a step whose |dN| is below tol is
  // taken straight, else shrunk to max(delta * adaptive_shrink, adaptive_safety delta tol / |dN|).
  double adaptive_tolerance = 1.0 / 64;
  double adaptive_safety = 0.9;
  double adaptive_shrink = 1.0 / 64;

  // --- The automatic step (§4.6) --------------------------------------------------------------
  // The first step's length and the longest step, as multiples of h; steps also end where the
  // plane leaves their face, so a step is rarely longer than its face.
  double automatic_first_step = 0.25;
  double automatic_max_step = 1.0;
  // The step guard (TraceOptions::max_steps) and the buffers count automatic steps as this
  // multiple of h: they are longer on every surface measured.
  double automatic_guard_step = 1.0 / 16;
  // The path's buffer is sized for a point (step or crossing) per this multiple of h: automatic
  // steps end on edges, and the polyline on M crosses about as many (sphere: 4.3 points per h).
  double automatic_points_step = 0.25;
  // The error controller (EmbeddedRk4Integrator::Control has the same for the tangent's error):
  // the next step aims at this fraction of the tolerance, grows by at most automatic_growth, and
  // a rejected one is retried at least automatic_shrink as long (the usual values of ODE codes).
  double automatic_safety = 0.9;
  double automatic_growth = 4.0;
  double automatic_shrink = 0.2;
  // The predicted shift of the plane (§4.6) is made only while it is at most this fraction of the
  // step: a geodesic leaving its normal section's plane faster has no useful third-order expansion
  // (near the corners of a patch, whose curvature is unbounded there). Measured: at 1 % the
  // ellipsoid's deviation doubled at 1e-8 h; at 0.1 % it falls with the tolerance.
  double lift_fraction = 0.001;
  // ... and only when it is more than this fraction of the tolerance.
  double lift_negligible = 0.01;
  // Attempts of one step (rejections by the error estimate, halvings on failed checks) before
  // the fallback walk.
  int automatic_tries = 16;

  // --- Termination (§4.5) ---------------------------------------------------------------------
  // A start direction whose part in the tangent plane is at most start_tangent of it is along the
  // normal there (trace()'s check of the seed, engine/trace.cpp, uses the same bound).
  double start_tangent = 1e-9;
  // The path has reached its length when L - s <= length_tolerance L.
  double length_tolerance = 1e-12;

  // --- Projection onto M (§4.2(iv)) -----------------------------------------------------------
  // The own-face rule only where the M-hat normal is within 60 degrees of the face's normal
  // (|n . n_f| > cos 60 degrees): a ray that grazes the face plane lands far from the point.
  double own_face_cos = 0.5;
  // How far the foot may lie along the normal: reach_gap times the distance from the M-hat point
  // to its parametric twin, plus reach_floor (|x| + 1) for a point on a flat patch (gap 0).
  double reach_gap = 4.0;
  double reach_floor = 1e-9;
  // A foot along the normal farther from the M-hat point than its parametric point is taken only
  // within foot_reach times the distance to the one-ring's nearest point (else that point is).
  double foot_reach = 2.0;
  // A one-ring face whose normal is this close to perpendicular to n has no foot along n.
  double ray_face_cos = 1e-12;

  // --- The polyline on M (§4.2(v)) ------------------------------------------------------------
  // Fans of more faces than this are not bridged: the line passes through their vertex instead.
  std::size_t fan_faces = 64;
  // Faces searched for a chain between consecutive chain faces that share no vertex.
  std::size_t gap_faces = 256;
  // The line meets a chain edge outside [-edge_parameter, 1 + edge_parameter] of it: it has left
  // the chain (the crossing is clamped to the edge's end and the chain is walked again).
  double edge_parameter = 1e-9;
  // |line x edge| <= parallel_sine |line| |edge|: the line runs along the edge, and crosses it
  // where the segment's midpoint projects.
  double parallel_sine = 1e-9;
};

}  // namespace geotrace::png1
