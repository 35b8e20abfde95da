<?xml version="1.0"?>
<robot name="fuzz">
  <link name="base"><collision><geometry><box size="0.12 0.02 0.02"/></geometry></collision></link>
  <link name="finger_l"><collision><origin xyz="0 0 0.05"/><geometry><box size="0.01 0.02 0.04"/></geometry></collision></link>
  <link name="finger_r"><collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.005" length="0.04"/></geometry></collision></link>
  <!-- a third link on a fixed joint -->
  <link name="cam"><visual><geometry><sphere radius="0.01"/></geometry></visual></link>
  <joint name="left" type="prismatic"><parent link="base"/><child link="finger_l"/><origin xyz="-0.01 0 0"/><axis xyz="-1 0 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
  <joint name="right" type="prismatic"><parent link="base"/><child link="finger_r"/><origin xyz="0.01 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
  <joint name="cam_mount" type="fixed"><parent link="base"/><child link="cam"/><origin xyz="0 0 -0.02" rpy="0 0 1.5708"/></joint>
</robot>
