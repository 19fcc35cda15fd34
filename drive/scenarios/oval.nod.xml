<nodes>
  <node id="n0" x="0.00" y="0.00" type="priority"/>
  <node id="n1" x="240.00" y="0.00" type="priority"/>
  <node id="n2" x="300.00" y="160.00" type="priority"/>
  <node id="n3" x="60.00" y="160.00" type="priority"/>
</nodes>
