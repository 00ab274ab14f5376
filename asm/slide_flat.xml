<?xml version="1.0" encoding="UTF-8"?>
<!-- Sec. 4.5 of the paper: press a flat object from the top and slide it along the table
     (Eq. 6 keeps the normal force within [force_min, force_max]). Tombatossals only: Melfa has no
     slide primitive (Table 5), so translating this for Melfa fails and names the state. -->
<statemachine name="slide_flat">
  <environment>
    <object name="speaker" shape="box" size="0.06 0.04 0.012" mass="0.12" model="speaker">
      <position>0.0 -0.05 0.012</position>
    </object>
  </environment>
  <state name="approach" type="move">
    <path><position object="speaker" offset="0 0 0.15"/></path>
    <movement>free</movement>
    <hand_shape>hook</hand_shape>
  </state>
  <state name="slide_object" type="slide">
    <path><position object="speaker" offset="0 0.12 0"/></path>
    <force_min>2</force_min>
    <force_max>12</force_max>
  </state>
  <state name="lift_hand" type="move">
    <path><position object="speaker" offset="0 0.12 0.15"/></path>
    <movement>guarded</movement>
  </state>
  <state name="success_end" type="success"/>
  <state name="fail_end" type="failure"/>
  <transition origin="approach" destination="slide_object"><success/></transition>
  <transition origin="slide_object" destination="lift_hand"><success/></transition>
  <transition origin="lift_hand" destination="success_end"><success/></transition>
</statemachine>
