MODULE RoSi3D_T_ROB1
  ! RoSi3D spray program of T_ROB1 (IRB4400_60), generated.
  ! Robot base in the world frame: [[-1250,0,0],[0.707106781,0,0,-0.707106781]]
  ! Planned duration 8.2 s after waiting 0 s.
  TASK PERS tooldata tSprayGun := [TRUE,[[120,0,120],[0.707106781,0,0.707106781,0]],[1.5,[40,0,100],[1,0,0,0],0,0,0]];
  PERS wobjdata wWorkpiece := [FALSE,TRUE,"",[[0,0,800],[1,0,0,0]],[[0,0,0],[1,0,0,0]]];
  CONST speeddata vProcess := [200,500,5000,1000];
  CONST speeddata vTransit := [500,500,5000,1000];
  CONST speeddata vJoint := [1000,500,5000,1000];
  CONST jointtarget jHome := [[0,0,0,0,30,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  PERS tasks tlRoSi{2} := [["T_ROB1"],["T_ROB2"]];
  VAR syncident syStart;
  VAR syncident sySprayDone;
  VAR syncident syDryDone;
  VAR triggdata trOn;
  VAR triggdata trOff;

  PROC main()
    ConfJ \On;
    ConfL \Off;
    TriggIO trOn, 0 \Start \DOp:=doSpray, 1;
    TriggIO trOff, 0 \DOp:=doSpray, 0;
    MoveAbsJ jHome, vJoint, fine, tSprayGun;
    WaitSyncTask syStart, tlRoSi;
    Path1;
    MoveAbsJ jHome, vJoint, fine, tSprayGun;
    WaitSyncTask \InPos, sySprayDone, tlRoSi;
    WaitSyncTask \InPos, syDryDone, tlRoSi;
  ENDPROC
ENDMODULE
