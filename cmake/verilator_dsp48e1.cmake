# The DSP48E1 model's oracle: yosys's simulation model of the primitive (module DSP48E1 in the
# installed yosys's xilinx/cells_sim.v), one instance per configuration, Verilated.
#
# lnt_dsp48e1_oracle(<target> CONFIGS <file>)
#   <file>: one configuration a line, `name PARAM=VALUE ...` (DSP48E1 parameters, Verilog
#   names and values; FROM=<earlier name> wires ACIN, BCIN, PCIN and CARRYCASCIN to that
#   instance's ACOUT, BCOUT, PCOUT and CARRYCASCOUT), `#` comments.
#   Defines the static library <target> holding the Verilated top `Vdsp48e1_oracle`, whose ports
#   are arrays with an element per configuration (wrapper written below). Where yosys or
#   Verilator is missing it defines nothing and sets <target>_MISSING to the reason.
#
# When CMake configures, the module is cut out of cells_sim.v into the build directory (never
# into the repository) and the wrapper is generated; Verilator runs then (and again at build time
# if either changes); the C++ it writes is compiled once, with the build.

# Writes `content` to `path` unless it already holds exactly that (so Verilator reruns only on a
# real change).
function(lnt_write_if_changed path content)
    if(EXISTS ${path})
        file(READ ${path} old)
        if(old STREQUAL content)
            return()
        endif()
    endif()
    file(WRITE ${path} "${content}")
endfunction()

function(lnt_dsp48e1_oracle target)
    cmake_parse_arguments(O "" "CONFIGS" "" ${ARGN})
    set(missing "")
    find_program(LNT_YOSYS_CONFIG yosys-config)
    set(datdir /usr/share/yosys)
    if(LNT_YOSYS_CONFIG)
        execute_process(COMMAND ${LNT_YOSYS_CONFIG} --datdir OUTPUT_VARIABLE out
                        RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
        if(rc EQUAL 0 AND NOT out STREQUAL "")
            set(datdir ${out})
        endif()
    endif()
    set(cells_sim ${datdir}/xilinx/cells_sim.v)
    if(NOT EXISTS ${cells_sim})
        list(APPEND missing "yosys is not installed (no ${cells_sim})")
    endif()
    find_package(verilator QUIET HINTS $ENV{VERILATOR_ROOT})
    if(NOT verilator_FOUND)
        list(APPEND missing "Verilator is not installed")
    endif()
    list(JOIN missing "; " missing)
    if(missing)
        string(APPEND missing " (scripts/setup.sh installs both)")
        message(STATUS "DSP48E1 differential test will skip: ${missing}")
        set(${target}_MISSING "${missing}" PARENT_SCOPE)
        return()
    endif()
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${cells_sim} ${O_CONFIGS})
    set(dir ${CMAKE_CURRENT_BINARY_DIR}/dsp48e1_oracle)

    # yosys's DSP48E1, verbatim, from `module DSP48E1 (` to its `endmodule`.
    file(READ ${cells_sim} text)
    string(FIND "${text}" "\nmodule DSP48E1 (" begin)
    if(begin LESS 0)
        message(FATAL_ERROR "${cells_sim} has no module DSP48E1")
    endif()
    string(SUBSTRING "${text}" ${begin} -1 text)
    string(FIND "${text}" "\nendmodule" end)
    math(EXPR end "${end} + 10")
    string(SUBSTRING "${text}" 0 ${end} text)
    lnt_write_if_changed(${dir}/dsp48e1_yosys.v "// Cut from ${cells_sim}${text}\n")

    # The wrapper: port arrays indexed by configuration, one DSP48E1 per configuration.
    file(STRINGS ${O_CONFIGS} lines)
    set(names "")
    set(instances "")
    set(n 0)
    foreach(line IN LISTS lines)
        string(REGEX REPLACE "#.*" "" line "${line}")
        string(STRIP "${line}" line)
        if(line STREQUAL "")
            continue()
        endif()
        string(REGEX REPLACE "[ \t]+" ";" words "${line}")
        list(POP_FRONT words name)
        set(params "")
        set(from "")
        set(preg 1)
        foreach(word IN LISTS words)
            if(NOT word MATCHES "^([A-Z_]+)=(.+)$")
                message(FATAL_ERROR "${O_CONFIGS}: '${word}' in '${name}' is not PARAM=VALUE")
            endif()
            set(key ${CMAKE_MATCH_1})
            set(value ${CMAKE_MATCH_2})
            if(key STREQUAL "FROM")
                list(FIND names ${value} from)
                if(from LESS 0)
                    message(FATAL_ERROR "${O_CONFIGS}: '${name}' cascades from '${value}', "
                                        "which is not an earlier configuration")
                endif()
                continue()
            endif()
            if(key STREQUAL "PREG")
                set(preg ${value})
            endif()
            if(NOT value MATCHES "^[0-9]+$" AND NOT value MATCHES "'")
                set(value "\"${value}\"")
            endif()
            list(APPEND params ".${key}(${value})")
        endforeach()
        list(APPEND names ${name})
        list(JOIN params ", " params)
        set(i ${n})
        if(from STREQUAL "")
            set(casc ".ACIN(acin[${i}]), .BCIN(bcin[${i}]), .PCIN(pcin[${i}]), .CARRYCASCIN(carrycascin[${i}])")
        else()
            set(casc ".ACIN(acout[${from}]), .BCIN(bcout[${from}]), .PCIN(pcout[${from}]), .CARRYCASCIN(carrycascout[${from}])")
        endif()
        # yosys ignores MULTSIGNIN, so it has no MULTSIGNOUT for a MACC-extend cycle: flag the
        # MULTSIGNOUT that came from one (through the P register, as MULTSIGNOUT does).
        set(macc_now "u${i}.OPMODEr[6:4] == 3'b100")
        if(preg)
            set(macc "    reg macc${i} = 0;
    always @(posedge clk) if (rst[${i}][5]) macc${i} <= 0; else if (ce[${i}][8]) macc${i} <= ${macc_now};
    assign macc_extend[${i}] = macc${i};
")
        else()
            set(macc "    assign macc_extend[${i}] = ${macc_now};\n")
        endif()
        string(APPEND instances "
    // ${name}
    DSP48E1 #(${params}) u${i} (
        .CLK(clk), .A(a[${i}]), .B(b[${i}]), .C(c[${i}]), .D(d[${i}]), ${casc},
        .MULTSIGNIN(multsignin[${i}]), .OPMODE(opmode[${i}]), .ALUMODE(alumode[${i}]),
        .INMODE(inmode[${i}]), .CARRYINSEL(carryinsel[${i}]), .CARRYIN(carryin[${i}]),
        .CEA1(ce[${i}][0]), .CEA2(ce[${i}][1]), .CEB1(ce[${i}][2]), .CEB2(ce[${i}][3]),
        .CEC(ce[${i}][4]), .CED(ce[${i}][5]), .CEAD(ce[${i}][6]), .CEM(ce[${i}][7]),
        .CEP(ce[${i}][8]), .CEINMODE(ce[${i}][9]), .CECTRL(ce[${i}][10]),
        .CEALUMODE(ce[${i}][11]), .CECARRYIN(ce[${i}][12]),
        .RSTA(rst[${i}][0]), .RSTB(rst[${i}][1]), .RSTC(rst[${i}][2]), .RSTD(rst[${i}][3]),
        .RSTM(rst[${i}][4]), .RSTP(rst[${i}][5]), .RSTINMODE(rst[${i}][6]),
        .RSTCTRL(rst[${i}][7]), .RSTALUMODE(rst[${i}][8]), .RSTALLCARRYIN(rst[${i}][9]),
        .P(p[${i}]), .PCOUT(pcout[${i}]), .ACOUT(acout[${i}]), .BCOUT(bcout[${i}]),
        .CARRYOUT(carryout[${i}]), .CARRYCASCOUT(carrycascout[${i}]),
        .MULTSIGNOUT(multsignout[${i}]), .PATTERNDETECT(patterndetect[${i}]),
        .PATTERNBDETECT(patternbdetect[${i}]), .OVERFLOW(overflow[${i}]),
        .UNDERFLOW(underflow[${i}]));
${macc}")
        math(EXPR n "${n} + 1")
    endforeach()
    lnt_write_if_changed(${dir}/dsp48e1_oracle.sv
"// Generated by cmake/verilator_dsp48e1.cmake from ${O_CONFIGS}.
// CE bits: A1 A2 B1 B2 C D AD M P INMODE CTRL ALUMODE CARRYIN; RST bits: A B C D M P INMODE
// CTRL ALUMODE ALLCARRYIN (bit 0 first).
module dsp48e1_oracle #(parameter N = ${n}) (
    input clk,
    input [29:0] a [N], input [17:0] b [N], input [47:0] c [N], input [24:0] d [N],
    input [29:0] acin [N], input [17:0] bcin [N], input [47:0] pcin [N],
    input carrycascin [N], input multsignin [N],
    input [6:0] opmode [N], input [3:0] alumode [N], input [4:0] inmode [N],
    input [2:0] carryinsel [N], input carryin [N], input [12:0] ce [N], input [9:0] rst [N],
    output [47:0] p [N], output [47:0] pcout [N], output [29:0] acout [N],
    output [17:0] bcout [N], output [3:0] carryout [N], output carrycascout [N],
    output multsignout [N], output patterndetect [N], output patternbdetect [N],
    output overflow [N], output underflow [N], output macc_extend [N]);
${instances}
endmodule
")
    # yosys chains the ALU's 12-bit segments through one vector (int_carry_in[3:1] =
    # int_carry_out[2:0]), a loop only at the vector level: Verilator evaluated it unsettled
    # (carries lost between segments). Split into parts it orders them; the module text stays as
    # yosys ships it.
    lnt_write_if_changed(${dir}/dsp48e1_oracle.vlt "`verilator_config
split_var -module \"DSP48E1\" -var \"int_carry_in\"
split_var -module \"DSP48E1\" -var \"int_carry_out\"
")
    add_library(${target} STATIC)
    # Each unknown value (X) becomes random bits from the test's seed, so an output the model
    # claims valid where yosys has none meets noise, not a convenient 0; registers power up at 0
    # (GSR).
    verilate(${target} SOURCES ${dir}/dsp48e1_oracle.vlt ${dir}/dsp48e1_oracle.sv ${dir}/dsp48e1_yosys.v
             TOP_MODULE dsp48e1_oracle PREFIX Vdsp48e1_oracle DIRECTORY ${dir}/verilated
             VERILATOR_ARGS -O3 --x-assign unique --x-initial 0 -Wno-fatal -Wno-lint -Wno-style
                            -Wno-COMBDLY -Wno-MULTIDRIVEN -Wno-INITIALDLY -Wno-UNOPTFLAT)
    # Generated from yosys's model, not code of ours to check: an Asan build leaves the
    # sanitizers out of it (they doubled its compile time); the test driving it stays checked.
    target_compile_options(${target} PRIVATE -w $<$<CONFIG:Asan>:-fno-sanitize=all>)
endfunction()
