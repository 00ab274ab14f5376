<?xml version="1.0" encoding="UTF-8"?>
<!-- Fig. 1-2 of the paper: approach an object, preshape, grasp it and lift it. -->
<statemachine name="grasp_lift">
  <environment>
    <object name="can" shape="cylinder" size="0.033 0.06" mass="0.35" model="can">
      <position>0.05 0.0 0.06</position>
    </object>
  </environment>
  <state name="approach" type="move">
    <path><position object="can" offset="0 0 0.18"/></path>
    <movement>free</movement>
    <hand_shape>open</hand_shape>
  </state>
  <state name="preshape_hand" type="move">
    <path><position object="can" offset="0 0 0.11"/></path>
    <movement>guarded</movement>
    <hand_shape>pinch_grasp_preshape</hand_shape>
  </state>
  <state name="grasp_object" type="grasp">
    <hand_shape>pinch_grasp</hand_shape>
  </state>
  <state name="lift_object" type="transport">
    <path><position object="can" offset="0 0 0.20"/></path>
    <movement>guarded</movement>
  </state>
  <state name="success_end" type="success"/>
  <state name="fail_end" type="failure"/>
  <transition origin="approach" destination="preshape_hand"><success/></transition>
  <transition origin="preshape_hand" destination="grasp_object"><success/></transition>
  <transition origin="grasp_object" destination="lift_object"><success/><grasp_stable/></transition>
  <transition origin="grasp_object" destination="fail_end"><grasp_lost/></transition>
  <transition origin="lift_object" destination="success_end"><success/><grasp_stable/></transition>
  <transition origin="lift_object" destination="fail_end"><grasp_lost/></transition>
</statemachine>
