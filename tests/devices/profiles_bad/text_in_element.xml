<!-- expect-line: 6 expect: unknown -->
<cutter schema="1" vendor="V" model="M" protocol="hpgl">
  <transports>
    <serial baud="9600" flow="xonxoff"/>
  </transports>
  <units per-mm="40" mode="x"/>
  <area width-mm="600" length-mm="1000"/>
  <speed min="1" max="80" default="20" unit="cm/s"/>
  <force min="10" max="400" default="80" unit="g"/>
  <tools>
    <tool name="knife" kind="knife"/>
  </tools>
  <buffer bytes="1024" fill="xonxoff"/>
</cutter>
