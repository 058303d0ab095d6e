<?xml version="1.0" encoding="UTF-8"?>
<fmiBuildDescription fmiVersion="3.0">
  <BuildConfiguration modelIdentifier="DuffingME">
    <SourceFileSet language="C99">
      <SourceFile name="duffing_me3.c"/>
    </SourceFileSet>
  </BuildConfiguration>
</fmiBuildDescription>
