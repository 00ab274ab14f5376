<?xml version="1.0" encoding="UTF-8"?>
<!-- Fig. 18a of the paper: push an object out of the way with the closed hand. -->
<statemachine name="push_away">
  <environment>
    <object name="blocker" shape="box" size="0.03 0.03 0.04" mass="0.15" model="small_box">
      <position>0.0 0.0 0.04</position>
    </object>
  </environment>
  <state name="approach" type="move">
    <path><position object="blocker" offset="-0.13 0 0.15"/></path>
    <movement>free</movement>
    <hand_shape>parallel</hand_shape>
  </state>
  <state name="descend" type="move">
    <path><position object="blocker" offset="-0.13 0 0.025"/></path>
    <movement>guarded</movement>
    <force_threshold>15</force_threshold>
  </state>
  <state name="push_object" type="push">
    <path><position object="blocker" offset="0.07 0 0.025"/></path>
    <movement>guarded</movement>
    <max_speed>0.08</max_speed>
  </state>
  <state name="retreat" type="move">
    <path><position object="blocker" offset="0.02 0 0.18"/></path>
    <movement>guarded</movement>
  </state>
  <state name="success_end" type="success"/>
  <state name="fail_end" type="failure"/>
  <transition origin="approach" destination="descend"><success/></transition>
  <transition origin="descend" destination="push_object"><success/></transition>
  <transition origin="push_object" destination="retreat"><success/></transition>
  <transition origin="retreat" destination="success_end"><success/></transition>
</statemachine>
