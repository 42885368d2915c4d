cmake_minimum_required(VERSION 3.8)
project(ride_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/AxisRms.msg"
  "msg/FleetCar.msg"
  "msg/FleetSummary.msg"
  "msg/MeasuredAxis.msg"
  "msg/Mode.msg"
  "msg/RideAdvice.msg"
  "msg/RideComfort.msg"
  "msg/RideComfortEn12299.msg"
  "msg/RideExposure.msg"
  "msg/RideMeasured.msg"
  "msg/RideModes.msg"
  "msg/RideRms.msg"
  "msg/RideTyre.msg"
  "msg/RideTyres.msg"
  DEPENDENCIES std_msgs builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
