<nodes>
  <node id="n0" x="60.00" y="0.00" type="priority"/>
  <node id="n1" x="400.00" y="0.00" type="priority"/>
  <node id="n2" x="600.00" y="80.00" type="priority"/>
  <node id="n3" x="540.00" y="300.00" type="priority"/>
  <node id="n4" x="200.00" y="300.00" type="priority"/>
  <node id="n5" x="0.00" y="220.00" type="priority"/>
</nodes>
