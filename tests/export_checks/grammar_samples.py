"""Known-good texts for the grammars: the examples of the export research notes
(/work/shared/export/NOTES.md sections 2.3 and 3.3, their illustrative `...` lines left out).
The self-test parses each and checks that typical typos of each do not parse. KRL lines are
stored with LF; `krl(text)` gives them CRLF endings."""

URSCRIPT = r"""def ur3_pick_and_place():
  # orcestra export of episode "ur3_pick_and_place" (schema 1, created 2026-12-17T04:51:37Z)
  # robot ur3 / model ur3 (UR3 CB3); playback rate 0.50; 3 of 4 taught waypoints shown
  # joints: URDF order shoulder_pan..wrist_3, rad, same sign and zero as the controller
  # poses:  p[x,y,z,rx,ry,rz] in the controller Base frame (= URDF base_link yawed by pi), m, rotation vector
  # TCP:    tool0 = tool flange; set_tcp below is the identity (no tool in the episode)
  set_tcp(p[0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000])
  global orc_a = 1.5708
  global orc_v = 1.5708
  textmsg("orcestra: ur3_pick_and_place, move to q0")
  movej([0.000000, -1.570796, 1.570796, -1.570796, -1.570796, 0.000000], a=orc_a, v=orc_v, r=0)
  # waypoint 1: tool0 at base_link (0.320, -0.070, 0.150) m = p[-0.320000, 0.070000, 0.150000, 2.221441, 2.221441, 0]
  movej([-0.565449, -1.265725, 2.061852, -2.366923, -1.570796, -0.565449], a=orc_a, v=orc_v, r=0.0200)
  # waypoint 2: tool0 at base_link (0.320, -0.070, 0.080) m
  movej([-0.565449, -0.991096, 2.131973, -2.711673, -1.570796, -0.565449], a=orc_a, v=orc_v, r=0.0200)
  # waypoint 3: tool0 at base_link (0.250, -0.270, 0.200) m
  movej([-1.134121, -1.248089, 1.741876, -2.064583, -1.570796, -1.134121], a=orc_a, v=orc_v, r=0.0000)
  textmsg("orcestra: ur3_pick_and_place done")
end
"""

KRL_SRC = r"""&ACCESS RVP
&REL 1
&COMMENT orcestra episode kr600_crate_inspection
&PARAM TEMPLATE = C:\KRC\Roboter\Template\vorgabe
&PARAM EDITMASK = *
DEF kr600_crate_inspection( )
;FOLD orcestra provenance
;  episode   kr600_crate_inspection (schema 1), created 2026-12-17T04:51:37Z
;  robot     kr600, model kr600_fortec (KUKA KR 600 R2830), base at world (3.000, 0.000, 0.000) m, yaw 0.0 deg
;  axes      A1..A6 = URDF joint_1..joint_6 in degrees (same sign, same zero)
;  speed     playback rate 0.50: $VEL_AXIS 50 %, $ACC_AXIS 25 % of the machine data maxima
;  tool/base $TOOL = $NULLFRAME (flange), $BASE = $NULLFRAME (= $ROBROOT = URDF base_link)
;ENDFOLD
;FOLD INI
;FOLD BASISTECH INI
GLOBAL INTERRUPT DECL 3 WHEN $STOPMESS==TRUE DO IR_STOPM ( )
INTERRUPT ON 3
BAS (#INITMOV,0 )
;ENDFOLD (BASISTECH INI)
;FOLD USER INI
;Make your modifications here
;ENDFOLD (USER INI)
;ENDFOLD (INI)
$TOOL = $NULLFRAME
$BASE = $NULLFRAME
$VEL_AXIS[1] = 50
$APO.CPTP = 50
$ADVANCE = 3
; BCO run: exact PTP to the episode start q0 (first motion of a program must be a full PTP)
PTP XQ0
PTP XP1 C_PTP ; taught waypoint 1, flange {X 1900.0,Y 300.0,Z 1400.0,A 0.0,B 90.0,C 0.0} mm/deg
PTP XP2 C_PTP ; taught waypoint 2, flange {X 1600.0,Y 0.0,Z 1150.0,A 0.0,B 90.0,C 0.0}
PTP XP3 ; taught waypoint 3 (exact stop), flange {X 200.0,Y 2300.0,Z 1400.0,A 0.0,B 90.0,C 0.0}
END
"""

KRL_DAT = r"""&ACCESS RVP
&REL 1
&PARAM TEMPLATE = C:\KRC\Roboter\Template\vorgabe
&PARAM EDITMASK = *
DEFDAT kr600_crate_inspection
; orcestra episode kr600_crate_inspection: axis targets in degrees
DECL E6AXIS XQ0={A1 0.0000,A2 -90.0000,A3 90.0000,A4 0.0000,A5 90.0000,A6 0.0000,E1 0.0,E2 0.0,E3 0.0,E4 0.0,E5 0.0,E6 0.0}
DECL E6AXIS XP1={A1 -8.9730,A2 -65.1130,A3 93.4080,A4 0.0000,A5 61.7050,A6 -8.9730,E1 0.0,E2 0.0,E3 0.0,E4 0.0,E5 0.0,E6 0.0}
DECL E6AXIS XP2={A1 0.0000,A2 -68.5340,A3 118.0060,A4 0.0000,A5 40.5280,A6 0.0000,E1 0.0,E2 0.0,E3 0.0,E4 0.0,E5 0.0,E6 0.0}
DECL E6AXIS XP3={A1 -85.0300,A2 -49.6280,A3 66.2210,A4 0.0000,A5 73.4070,A6 -85.0300,E1 0.0,E2 0.0,E3 0.0,E4 0.0,E5 0.0,E6 0.0}
ENDDAT
"""


def krl(text):
    return text.replace("\n", "\r\n")
