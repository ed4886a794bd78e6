<?xml version="1.0"?>
<!-- The workbench's Drake model package: models load as package://workbench_models/<device>/... -->
<package format="2">
  <name>workbench_models</name>
  <version>0.1.0</version>
  <description>Models of the soft grippers reproduced by the workbench, one folder per device, plus objects/.</description>
  <maintainer email="workbench@example.org">workbench</maintainer>
  <license>MIT</license>
</package>
