# Shadow Dexterous Hand (right), vector retargeting: dex-retargeting's
# teleop config (configs/teleop/shadow_hand_right.yml), read by db_tools
# retarget. Ten vectors: palm to each fingertip and to each middle phalanx.
name: shadow_hand_right
# DexPilot's pinch idea, ours: thumb-finger pairs closer than below_mm in the human hand are pulled to the
# human's gap (docs/retargeting.md, "Pinches": settings chosen on db_tools pinch-figures --seed 505)
pinch: { below_mm: 20, weight: 3 }
retargeting:
  type: vector
  urdf_path: shadow_hand/shadow_hand_right.urdf
  target_origin_link_names: [ "palm", "palm", "palm", "palm", "palm", "palm", "palm", "palm", "palm", "palm" ]
  target_task_link_names: [ "thtip", "fftip", "mftip", "rftip", "lftip", "thmiddle", "ffmiddle", "mfmiddle", "rfmiddle", "lfmiddle" ]
  scaling_factor: 1.2
  target_link_human_indices: [ [ 0, 0, 0, 0, 0, 0, 0, 0, 0, 0 ], [ 4, 8, 12, 16, 20, 2, 6, 10, 14, 18 ] ]
  low_pass_alpha: 0.2  # read, not used
