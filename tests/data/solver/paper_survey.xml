<?xml version="1.0" encoding="UTF-8"?>
<LandXML xmlns="http://www.landxml.org/schema/LandXML-1.2" version="1.2" date="2026-12-14" time="09:00:00">
  <Units>
    <Metric areaUnit="squareMeter" linearUnit="meter" volumeUnit="cubicMeter" temperatureUnit="celsius" pressureUnit="milliBars"/>
  </Units>
  <CoordinateSystem name="site"/>
  <CgPoints>
    <CgPoint name="C1" code="roof">2.6420 0.8670 0.071</CgPoint>
    <CgPoint name="C2" code="roof">1.6580 0.8820 0.045</CgPoint>
    <CgPoint name="C3" code="roof">1.6900 1.3770 0.317</CgPoint>
    <CgPoint name="C4" code="roof">1.6755 1.8603 0.0511</CgPoint>
    <CgPoint name="C5" code="roof">2.6616 1.8455 0.0791</CgPoint>
    <CgPoint name="C6" code="roof">3.9251 1.3620 -0.1980</CgPoint>
    <CgPoint name="201" code="target">4.2684 1.3639 -0.6078</CgPoint>
    <CgPoint name="202" code="target">4.1908 -0.2730 -1.4255</CgPoint>
    <CgPoint name="203" code="target">4.1660 2.9205 -1.4310</CgPoint>
    <CgPoint name="204" code="target">4.1458 3.6051 -1.4314</CgPoint>
  </CgPoints>
</LandXML>
