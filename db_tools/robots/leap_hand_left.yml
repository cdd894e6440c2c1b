# LEAP Hand (left), vector retargeting: dex-retargeting's teleop config
# (configs/teleop/leap_hand_left.yml), read by db_tools retarget; it
# follows the left hand of the entry's angles (the right hand's mirror image).
name: leap_hand_left
hand: left
# DexPilot's pinch idea, ours: thumb-finger pairs closer than below_mm in the human hand are pulled to the
# human's gap (docs/retargeting.md, "Pinches": settings chosen on db_tools pinch-figures --seed 505)
pinch: { below_mm: 20, weight: 3 }
retargeting:
  type: vector
  urdf_path: leap_hand/leap_hand_left.urdf
  target_origin_link_names: [ "base", "base", "base", "base" ]
  target_task_link_names: [ "thumb_tip_head", "index_tip_head", "middle_tip_head", "ring_tip_head" ]
  scaling_factor: 1.6
  target_link_human_indices: [ [ 0, 0, 0, 0 ], [ 4, 8, 12, 16 ] ]
  low_pass_alpha: 0.2  # read, not used
