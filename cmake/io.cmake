# shapesac::io — the file readers and writers (include/shapesac/io/). Links
# liblzf (PCD binary_compressed) and libpng (16-bit depth PNG). The core target
# stays header-only with Eigen alone.
if(NOT SHAPESAC_BUILD_IO)
  return()
endif()
find_package(PNG QUIET)
find_path(LZF_INCLUDE_DIR lzf.h PATH_SUFFIXES liblzf)
find_library(LZF_LIBRARY lzf)
if(NOT PNG_FOUND OR NOT LZF_INCLUDE_DIR OR NOT LZF_LIBRARY)
  message(STATUS "shapesac::io disabled: needs libpng-dev and liblzf-dev")
  set(SHAPESAC_HAVE_IO OFF CACHE INTERNAL "")
  return()
endif()
set(SHAPESAC_HAVE_IO ON CACHE INTERNAL "")
add_library(shapesac_io INTERFACE)
add_library(shapesac::io ALIAS shapesac_io)
set_target_properties(shapesac_io PROPERTIES EXPORT_NAME io)
target_include_directories(shapesac_io INTERFACE $<BUILD_INTERFACE:${LZF_INCLUDE_DIR}> $<INSTALL_INTERFACE:${LZF_INCLUDE_DIR}>)
target_link_libraries(shapesac_io INTERFACE shapesac PNG::PNG ${LZF_LIBRARY})
install(TARGETS shapesac_io EXPORT shapesacIoTargets)
install(EXPORT shapesacIoTargets NAMESPACE shapesac:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shapesac)

# shapesac::freenect — the libfreenect (Kinect v1) adapter. The header loads
# libfreenect at run time (dlopen), so this target links only libdl; the
# adapter reports a clear error when the library or a device is missing.
add_library(shapesac_freenect INTERFACE)
add_library(shapesac::freenect ALIAS shapesac_freenect)
set_target_properties(shapesac_freenect PROPERTIES EXPORT_NAME freenect)
target_link_libraries(shapesac_freenect INTERFACE shapesac_io ${CMAKE_DL_LIBS})
install(TARGETS shapesac_freenect EXPORT shapesacIoTargets)
