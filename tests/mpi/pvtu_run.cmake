# CTest: test_mpi_vtk writes a .pvd series of .pvtu frames on RANKS ranks into OUT, then
# check_pvtu.py reads it with VTK's parallel reader and checks that every grain is there once.
# -DMPIEXEC=<mpiexec> -DRANKS=<n> -DWRITER=<test_mpi_vtk> -DPYTHON=<python with VTK> -DSCRIPT=<check_pvtu.py> -DOUT=<folder>
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${MPIEXEC} -n ${RANKS} --oversubscribe ${WRITER} ${OUT} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "test_mpi_vtk failed (${rc})")
endif()
execute_process(COMMAND ${PYTHON} ${SCRIPT} ${OUT} 256 ${RANKS} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_pvtu.py failed (${rc})")
endif()
