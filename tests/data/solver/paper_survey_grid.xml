<?xml version="1.0" encoding="UTF-8"?>
<LandXML xmlns="http://www.landxml.org/schema/LandXML-1.2" version="1.2" date="2026-12-14" time="09:00:00">
  <Units>
    <Metric areaUnit="squareMeter" linearUnit="meter" volumeUnit="cubicMeter" temperatureUnit="celsius" pressureUnit="milliBars"/>
  </Units>
  <CoordinateSystem name="site"/>
  <CgPoints>
    <CgPoint name="C1" code="roof">5400002.6420 500000.8670 0.071</CgPoint>
    <CgPoint name="C2" code="roof">5400001.6580 500000.8820 0.045</CgPoint>
    <CgPoint name="C3" code="roof">5400001.6900 500001.3770 0.317</CgPoint>
    <CgPoint name="C4" code="roof">5400001.6755 500001.8603 0.0511</CgPoint>
    <CgPoint name="C5" code="roof">5400002.6616 500001.8455 0.0791</CgPoint>
    <CgPoint name="C6" code="roof">5400003.9251 500001.3620 -0.1980</CgPoint>
    <CgPoint name="201" code="target">5400004.2684 500001.3639 -0.6078</CgPoint>
    <CgPoint name="202" code="target">5400004.1908 499999.7270 -1.4255</CgPoint>
    <CgPoint name="203" code="target">5400004.1660 500002.9205 -1.4310</CgPoint>
    <CgPoint name="204" code="target">5400004.1458 500003.6051 -1.4314</CgPoint>
  </CgPoints>
</LandXML>
