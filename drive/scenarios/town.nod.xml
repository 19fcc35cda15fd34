<nodes>
  <node id="j00" x="0.00" y="0.00" type="priority"/>
  <node id="j10" x="150.00" y="0.00" type="priority"/>
  <node id="j20" x="300.00" y="0.00" type="priority"/>
  <node id="j30" x="450.00" y="0.00" type="priority"/>
  <node id="j40" x="600.00" y="0.00" type="priority"/>
  <node id="j01" x="0.00" y="130.00" type="priority"/>
  <node id="j11" x="150.00" y="130.00" type="traffic_light"/>
  <node id="j21" x="300.00" y="130.00" type="traffic_light"/>
  <node id="j31" x="450.00" y="130.00" type="traffic_light"/>
  <node id="j41" x="600.00" y="130.00" type="priority"/>
  <node id="j02" x="0.00" y="260.00" type="priority"/>
  <node id="j12" x="150.00" y="260.00" type="priority"/>
  <node id="j22" x="300.00" y="260.00" type="traffic_light"/>
  <node id="j32" x="450.00" y="260.00" type="priority"/>
  <node id="j42" x="600.00" y="260.00" type="priority"/>
  <node id="j03" x="0.00" y="390.00" type="priority"/>
  <node id="j13" x="150.00" y="390.00" type="priority"/>
  <node id="j23" x="300.00" y="390.00" type="priority"/>
  <node id="j33" x="450.00" y="390.00" type="priority"/>
  <node id="j43" x="600.00" y="390.00" type="priority"/>
</nodes>
