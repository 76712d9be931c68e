# engine/: the Vulkan runtime (vk), CPU references (reference), ops and the SIO-Net model.
# Order matters: a layer is added after the layers it links.
foreach(layer vk reference ops model session)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt")
    add_subdirectory(${layer})
  endif()
endforeach()
