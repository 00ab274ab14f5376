<?xml version="1.0" encoding="UTF-8"?>
<!-- Fig. 14 / Fig. 18b of the paper: pick an object and place it at a destination.
     The required parameters of the box-emptying loop are the object (its approach point) and the
     place position; both have defaults here and can be bound with set PARAM=x,y,z. -->
<statemachine name="pick_and_place">
  <parameters>
    <parameter name="place" type="position" default="0.0 0.14 0.0"/>
  </parameters>
  <environment>
    <object name="can" shape="cylinder" size="0.033 0.06" mass="0.35" model="can">
      <position>0.05 -0.06 0.06</position>
    </object>
  </environment>
  <state name="approach" type="move">
    <path><position object="can" offset="0 0 0.18"/></path>
    <movement>free</movement>
    <hand_shape>open</hand_shape>
  </state>
  <state name="pregrasp" type="move">
    <path><position object="can" offset="0 0 0.11"/></path>
    <movement>guarded</movement>
    <hand_shape>cylindrical</hand_shape>
  </state>
  <state name="grasp" type="grasp">
    <hand_shape>cylindrical</hand_shape>
  </state>
  <state name="lift" type="transport">
    <path><position object="can" offset="0 0 0.20"/></path>
    <movement>guarded</movement>
  </state>
  <state name="carry" type="transport">
    <path><position param="place" offset="0 0 0.22"/></path>
    <movement>free</movement>
  </state>
  <state name="put_down" type="place">
    <path><position param="place" offset="0 0 0.07"/></path>
    <movement>guarded</movement>
    <force_threshold>4.0</force_threshold>
  </state>
  <state name="let_go" type="release">
    <retreat>0.12</retreat>
  </state>
  <state name="success_end" type="success"/>
  <state name="fail_end" type="failure"/>
  <transition origin="approach" destination="pregrasp"><success/></transition>
  <transition origin="pregrasp" destination="grasp"><success/></transition>
  <transition origin="grasp" destination="lift"><success/><grasp_stable/></transition>
  <transition origin="grasp" destination="fail_end"><grasp_lost/></transition>
  <transition origin="lift" destination="carry"><success/><grasp_stable/></transition>
  <transition origin="lift" destination="fail_end"><grasp_lost/></transition>
  <transition origin="carry" destination="put_down"><success/><grasp_stable/></transition>
  <transition origin="carry" destination="fail_end"><grasp_lost/></transition>
  <transition origin="put_down" destination="let_go"><success/></transition>
  <transition origin="let_go" destination="success_end"><success/></transition>
</statemachine>
