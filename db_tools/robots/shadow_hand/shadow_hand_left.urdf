<?xml version="1.0"?>
<!-- The kinematics of dexsuite/dex-urdf robots/hands/shadow_hand/shadow_hand_left.urdf at commit 93505db3c0b29b4a80bd359048de7d39c9ea3218:
     links, joints, origins, axes and limits as there; visual, collision and inertial
     elements, materials and meshes removed (db_tools retarget needs none of them).
     Licence: LICENSE beside this file. -->
<robot name="shadow_left">
  <link name="world" />
  <joint name="world_joint" type="fixed">
    <parent link="world" />
    <child link="forearm" />
    <origin rpy="0.0 0.0 1.57079" xyz="0.0 0.0 0.0" />
  </joint>
  <link name="forearm">
    </link>
  <link name="wrist">
    </link>
  <joint name="WRJ2" type="revolute">
    <parent link="forearm" />
    <child link="wrist" />
    <origin rpy="0 0 0" xyz="0 -0.010 0.21301" />
    <axis xyz="0 -1 0" />
    <limit effort="10" lower="-0.523598775598" upper="0.174532925199" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="palm">
    </link>
  <joint name="ee_fixed_joint" type="fixed">
    <parent link="palm" />
    <child link="ee_link" />
    <origin rpy="0.0 0.0 0.0" xyz="0.0 0.0 0.00" />
  </joint>
  <link name="ee_link" />
  <joint name="WRJ1" type="revolute">
    <parent link="wrist" />
    <child link="palm" />
    <origin rpy="0 0 0" xyz="0 0 0.034" />
    <axis xyz="1 0 0" />
    <limit effort="30" lower="-0.698131700798" upper="0.488692190558" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="imu" />
  <joint name="palm_to_imu" type="fixed">
    <parent link="palm" />
    <child link="imu" />
    <origin rpy="-1.5707963 3.141592 0.0" xyz="0.01785 0.00765 0.049125" />
  </joint>
  <link name="ffknuckle">
    </link>
  <joint name="FFJ4" type="revolute">
    <parent link="palm" />
    <child link="ffknuckle" />
    <origin rpy="0 0 0" xyz="-0.033 0 0.095" />
    <axis xyz="0 1 0" />
    <limit effort="2" lower="-0.349065850399" upper="0.349065850399" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="ffproximal">
    </link>
  <joint name="FFJ3" type="revolute">
    <parent link="ffknuckle" />
    <child link="ffproximal" />
    <origin rpy="0 0 0" xyz="0 0 0" />
    <axis xyz="1 0 0" />
    <limit effort="2" lower="-0.261799387799" upper="1.57079632679" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="ffmiddle">
    </link>
  <joint name="FFJ2" type="revolute">
    <parent link="ffproximal" />
    <child link="ffmiddle" />
    <origin rpy="0 0 0" xyz="0 0 0.045" />
    <axis xyz="1 0 0" />
    <limit effort="2" lower="0" upper="1.57079632679" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="ffdistal">
    
    </link>
  <joint name="FFJ1" type="revolute">
    <parent link="ffmiddle" />
    <child link="ffdistal" />
    <origin rpy="0 0 0" xyz="0 0 0.025" />
    <axis xyz="1 0 0" />
    <limit effort="2" lower="0" upper="1.57079632679" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="fftip">
    </link>
  <joint name="FFtip" type="fixed">
    <parent link="ffdistal" />
    <child link="fftip" />
    <origin rpy="0 0 0" xyz="0 0 0.026" />
  </joint>
  <link name="mfknuckle">
    </link>
  <joint name="MFJ4" type="revolute">
    <parent link="palm" />
    <child link="mfknuckle" />
    <origin rpy="0 0 0" xyz="-0.011 0 0.099" />
    <axis xyz="0 1 0" />
    <limit effort="2" lower="-0.349065850399" upper="0.349065850399" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="mfproximal">
    </link>
  <joint name="MFJ3" type="revolute">
    <parent link="mfknuckle" />
    <child link="mfproximal" />
    <origin rpy="0 0 0" xyz="0 0 0" />
    <axis xyz="1 0 0" />
    <limit effort="2" lower="-0.261799387799" upper="1.57079632679" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="mfmiddle">
    </link>
  <joint name="MFJ2" type="revolute">
    <parent link="mfproximal" />
    <child link="mfmiddle" />
    <origin rpy="0 0 0" xyz="0 0 0.045" />
    <axis xyz="1 0 0" />
    <limit effort="2" lower="0" upper="1.57079632679" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="mfdistal">
    
    </link>
  <joint name="MFJ1" type="revolute">
    <parent link="mfmiddle" />
    <child link="mfdistal" />
    <origin rpy="0 0 0" xyz="0 0 0.025" />
    <axis xyz="1 0 0" />
    <limit effort="2" lower="0" upper="1.57079632679" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="mftip">
    </link>
  <joint name="MFtip" type="fixed">
    <parent link="mfdistal" />
    <child link="mftip" />
    <origin rpy="0 0 0" xyz="0 0 0.026" />
  </joint>
  <link name="rfknuckle">
    </link>
  <joint name="RFJ4" type="revolute">
    <parent link="palm" />
    <child link="rfknuckle" />
    <origin rpy="0 0 0" xyz="0.011 0 0.095" />
    <axis xyz="0 -1 0" />
    <limit effort="2" lower="-0.349065850399" upper="0.349065850399" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="rfproximal">
    </link>
  <joint name="RFJ3" type="revolute">
    <parent link="rfknuckle" />
    <child link="rfproximal" />
    <origin rpy="0 0 0" xyz="0 0 0" />
    <axis xyz="1 0 0" />
    <limit effort="2" lower="-0.261799387799" upper="1.57079632679" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="rfmiddle">
    </link>
  <joint name="RFJ2" type="revolute">
    <parent link="rfproximal" />
    <child link="rfmiddle" />
    <origin rpy="0 0 0" xyz="0 0 0.045" />
    <axis xyz="1 0 0" />
    <limit effort="2" lower="0" upper="1.57079632679" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="rfdistal">
    
    </link>
  <joint name="RFJ1" type="revolute">
    <parent link="rfmiddle" />
    <child link="rfdistal" />
    <origin rpy="0 0 0" xyz="0 0 0.025" />
    <axis xyz="1 0 0" />
    <limit effort="2" lower="0" upper="1.57079632679" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="rftip">
    </link>
  <joint name="RFtip" type="fixed">
    <parent link="rfdistal" />
    <child link="rftip" />
    <origin rpy="0 0 0" xyz="0 0 0.026" />
  </joint>
  <link name="lfmetacarpal">
    </link>
  <joint name="LFJ5" type="revolute">
    <parent link="palm" />
    <child link="lfmetacarpal" />
    <origin rpy="0 0.9599 0" xyz="0.033 0 0.02071" />
    <axis xyz="1 0 0" />
    <limit effort="2" lower="0" upper="0.785398163397" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="lfknuckle">
    </link>
  <joint name="LFJ4" type="revolute">
    <parent link="lfmetacarpal" />
    <child link="lfknuckle" />
    <origin rpy="0 -0.9599 0" xyz="-0.05397275 0 0.03779463" />
    <axis xyz="0 -1 0" />
    <limit effort="2" lower="-0.349065850399" upper="0.349065850399" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="lfproximal">
    </link>
  <joint name="LFJ3" type="revolute">
    <parent link="lfknuckle" />
    <child link="lfproximal" />
    <origin rpy="0 0 0" xyz="0 0 0" />
    <axis xyz="1 0 0" />
    <limit effort="2" lower="-0.261799387799" upper="1.57079632679" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="lfmiddle">
    </link>
  <joint name="LFJ2" type="revolute">
    <parent link="lfproximal" />
    <child link="lfmiddle" />
    <origin rpy="0 0 0" xyz="0 0 0.045" />
    <axis xyz="1 0 0" />
    <limit effort="2" lower="0" upper="1.57079632679" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="lfdistal">
    
    </link>
  <joint name="LFJ1" type="revolute">
    <parent link="lfmiddle" />
    <child link="lfdistal" />
    <origin rpy="0 0 0" xyz="0 0 0.025" />
    <axis xyz="1 0 0" />
    <limit effort="2" lower="0" upper="1.57079632679" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="lftip">
    </link>
  <joint name="LFtip" type="fixed">
    <parent link="lfdistal" />
    <child link="lftip" />
    <origin rpy="0 0 0" xyz="0 0 0.026" />
  </joint>
  <link name="thbase">
    </link>
  <joint name="THJ5" type="revolute">
    <parent link="palm" />
    <child link="thbase" />
    <origin rpy="-0.785398163397 0 1.57079632679" xyz="-0.034 -0.00858 0.029" />
    <axis xyz="0 0 1" />
    <limit effort="5.0" lower="-1.0471975512" upper="1.0471975512" velocity="4.0" />
    <dynamics damping="0.2" />
  </joint>
  <link name="thproximal">
    </link>
  <joint name="THJ4" type="revolute">
    <parent link="thbase" />
    <child link="thproximal" />
    <origin rpy="0 0 0" xyz="0 0 0" />
    <axis xyz="0 -1 0" />
    <limit effort="3" lower="0.0" upper="1.2217304764" velocity="4.0" />
    <dynamics damping="0.2" />
  </joint>
  <link name="thhub">
    </link>
  <joint name="THJ3" type="revolute">
    <parent link="thproximal" />
    <child link="thhub" />
    <origin rpy="0 0 0" xyz="0 0 0.038" />
    <axis xyz="0 -1 0" />
    <limit effort="2.0" lower="-0.209439510239" upper="0.209439510239" velocity="4.0" />
    <dynamics damping="0.2" />
  </joint>
  <link name="thmiddle">
    </link>
  <joint name="THJ2" type="revolute">
    <parent link="thhub" />
    <child link="thmiddle" />
    <origin rpy="0 0 0" xyz="0 0 0" />
    <axis xyz="1 0 0" />
    <limit effort="2.0" lower="-0.698131700798" upper="0.698131700798" velocity="2.0" />
    <dynamics damping="0.1" />
  </joint>
  <link name="thdistal">
    
    </link>
  <joint name="THJ1" type="revolute">
    <parent link="thmiddle" />
    <child link="thdistal" />
    <origin rpy="0 0 0" xyz="0 0 0.032" />
    <axis xyz="1 0 0" />
    <limit effort="1.0" lower="-0.261799387799" upper="1.57079632679" velocity="4.0" />
    <dynamics damping="0.2" />
  </joint>
  <link name="thtip">
    </link>
  <joint name="THtip" type="fixed">
    <parent link="thdistal" />
    <child link="thtip" />
    <origin rpy="0 0 0" xyz="0 0 0.0275" />
  </joint>
</robot>
