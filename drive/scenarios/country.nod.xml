<nodes>
  <node id="n0" x="652.42" y="0.00" type="priority"/>
  <node id="n1" x="439.37" y="439.37" type="priority"/>
  <node id="n2" x="0.00" y="543.62" type="priority"/>
  <node id="n3" x="-438.32" y="438.32" type="priority"/>
  <node id="n4" x="-547.58" y="0.00" type="priority"/>
  <node id="n5" x="-409.16" y="-409.16" type="priority"/>
  <node id="n6" x="-0.00" y="-656.38" type="priority"/>
  <node id="n7" x="410.21" y="-410.21" type="priority"/>
</nodes>
