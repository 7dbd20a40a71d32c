# uavform_embed_bytes(VAR FILE): VAR becomes FILE's bytes as a C array
# initialiser ("0x67,0x6c,...", one line), and FILE a configure
# dependency, so an edited asset is compiled in again.
function(uavform_embed_bytes var file)
  file(READ ${file} hex HEX)
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
  set(${var} "${bytes}" PARENT_SCOPE)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
endfunction()
