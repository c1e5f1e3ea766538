#pragma once
// The twin's revision: bumped whenever a change to the twin (physics, grasp assist, scene,
// tasks) changes what the same policy does on the same seed, so that results measured on
// different twins are told apart. `gendp eval` writes it into eval.json (files without it
// are revision 1) and scripts/results_table.py marks cells from an older revision.
//   1: up to 2026-12-14.
//   2: the grasp assist needs both finger pads to squeeze the object (RobotBody::fingers_squeeze);
//      fingertips resting on an object's top no longer glue it to the hand.
//   3: the grasp assist holds a long object (a pencil) as flat pads squeezing it leave it,
//      square to the fingers (TaskConfig::grasp_assist_aligns on by default; 2026-12-22).
//   4: the arm controller's IK does not restart out of the previous tick's basin
//      (ArmControllerConfig::ik_restarts 0): a target the wrist cannot reach stalls the arm at
//      the limit instead of jumping a joint by radians in one tick and throwing the arm
//      (the "object left the table" blow-ups of Insert Pencil; 2026-12-22).
//   5: contact physics: split impulse for every rigid-body penetration (World), 500 Hz physics
//      (TaskConfig::physics_hz, was 250) and rolling friction on the mug (HangMugTask): a mug
//      released onto the branch, or hanging on it, is no longer thrown off the tree or left
//      swinging until it walks off (2026-12-24).
namespace gendp::sim {

inline constexpr int kTwinRevision = 5;

// The oracles' revision: bumped whenever a change to an oracle changes the demonstrations it
// records (what a policy does on a seed is unchanged). `gendp collect` writes both revisions
// into every demonstration file (platform/episode_file.h, `gendp_provenance`).
//   1: the oracles as of 2026-12-15 (files written before that day carry no provenance).
//   2: the Insert Pencil oracle opens the fingers 7 cm before a grasp, not 3 cm
//      (InsertPencilOracle::kOpenWidth; 2026-12-22).
//   3: the Insert Pencil oracle plans its grasp (either way across the pencil) and its turn
//      into the hole (the short or the long way round) to keep joint 7 at least 0.4 rad from
//      its limits where it can (InsertPencilOracle::kWristMarginRad; 2026-12-22).
inline constexpr int kOracleRevision = 3;

}  // namespace gendp::sim
