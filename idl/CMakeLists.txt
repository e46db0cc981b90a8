# Topic types, compiled from the one IDL by both vendors' code generators at build time.
# Generated code lives only in the build tree:
#   <build>/idl/gen/fastdds/riderless{.h,.cxx,PubSubTypes.h,PubSubTypes.cxx}   (fastddsgen)
#   <build>/idl/gen/cyclonedds/riderless{.h,.c}                                (idlc)
# Each backend in bus/ includes its own as "fastdds/riderless.h" or
# "cyclonedds/riderless.h", so the two never meet in one translation unit.

set(idl ${CMAKE_CURRENT_SOURCE_DIR}/riderless.idl)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)

set(fast_out ${gen}/fastdds/riderless.h ${gen}/fastdds/riderless.cxx
             ${gen}/fastdds/riderlessPubSubTypes.h ${gen}/fastdds/riderlessPubSubTypes.cxx)
# -typeros2 is deliberately absent: it changes the type names, which must stay the IDL's
# scoped names to match Cyclone's.
add_custom_command(
  OUTPUT ${fast_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/fastdds
  COMMAND ${FASTDDSGEN} -replace -d ${gen}/fastdds ${idl} > ${gen}/fastddsgen.log
  DEPENDS ${idl}
  COMMENT "fastddsgen riderless.idl"
  VERBATIM)

set(cyclone_out ${gen}/cyclonedds/riderless.h ${gen}/cyclonedds/riderless.c)
add_custom_command(
  OUTPUT ${cyclone_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/cyclonedds
  COMMAND ${IDLC} -o ${gen}/cyclonedds ${idl}
  DEPENDS ${idl}
  COMMENT "idlc riderless.idl"
  VERBATIM)

add_library(riderless_idl_fastdds STATIC
  ${gen}/fastdds/riderless.cxx ${gen}/fastdds/riderlessPubSubTypes.cxx)
target_include_directories(riderless_idl_fastdds PUBLIC ${gen})
target_link_libraries(riderless_idl_fastdds PUBLIC fastrtps fastcdr)
set_target_properties(riderless_idl_fastdds PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(riderless_idl_cyclonedds STATIC ${gen}/cyclonedds/riderless.c)
target_include_directories(riderless_idl_cyclonedds PUBLIC ${gen})
target_link_libraries(riderless_idl_cyclonedds PUBLIC CycloneDDS::ddsc)
set_target_properties(riderless_idl_cyclonedds PROPERTIES POSITION_INDEPENDENT_CODE ON)
