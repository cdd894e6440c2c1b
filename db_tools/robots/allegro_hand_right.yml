# Allegro Hand (right), vector retargeting: dex-retargeting's teleop config
# (configs/teleop/allegro_hand_right.yml), read by db_tools retarget.
name: allegro_hand_right
# DexPilot's pinch idea, ours: thumb-finger pairs closer than below_mm in the human hand are pulled to the
# human's gap (docs/retargeting.md, "Pinches": settings chosen on db_tools pinch-figures --seed 505)
pinch: { below_mm: 20, weight: 3 }
retargeting:
  type: vector
  urdf_path: allegro_hand/allegro_hand_right.urdf
  target_origin_link_names: [ "wrist", "wrist", "wrist", "wrist" ]
  target_task_link_names: [ "link_15.0_tip", "link_3.0_tip", "link_7.0_tip", "link_11.0_tip" ]
  scaling_factor: 1.6
  # human keypoints (MediaPipe order) of each vector's origin and tip: wrist to thumb, index, middle, ring tips
  target_link_human_indices: [ [ 0, 0, 0, 0 ], [ 4, 8, 12, 16 ] ]
  low_pass_alpha: 0.2  # read, not used: each entry is retargeted once, with no temporal filter
