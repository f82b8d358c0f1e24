// Deliberately misformatted: format_check_reports_findings must fail on it.
int  misformatted( int a,int b ){return a+b;}
